// The receding-horizon core both controllers share (eq. optimal_input, and the fallback of
// agent/fallback.hpp): the plan kept from one sampling instant to the next, its warm start, the
// usable check of a solve, the recovery solve, the shift of the plan after a failed solve and
// the brake once nothing of it is left. AgentController (one agent's NMPC) and
// CentralizedController (the baseline over the whole team) keep their plans in a RecedingPlan and
// take each instant's decision with solveOrFallBack; what differs between them is only how the
// decided input is formed (one agent's clip and safety-filtered brake, or each agent's block).
#pragma once

#include <Eigen/Core>

#include "cotrans/agent/fallback.hpp"
#include "cotrans/solver/nlp.hpp"

namespace cotrans {

/// The plan a controller executes: a multiple-shooting point w = [x_0, u_0, ..., u_{N-1}, x_N,
/// (extra)] of the last usable solve, shifted by one stage per instant it stood in for a failed
/// solve (shiftPlan), with its age.
class RecedingPlan {
 public:
  /// N stages, states of dimension nx, inputs of dimension nu.
  RecedingPlan(int horizon, int nx, int nu) : horizon_(horizon), nx_(nx), nu_(nu) {}

  bool has() const { return has_; }
  /// Sampling instants since the plan was solved (0 right after a usable solve).
  int age() const { return age_; }
  /// The plan's point (its primal w and duals), valid while has().
  const NlpPoint& point() const { return point_; }
  const Eigen::VectorXd& w() const { return point_.w; }
  /// The plan one stage on: what the next solve starts from (its stages 1..N-1 known).
  Eigen::VectorXd shifted() const { return shiftPlan(point_.w, horizon_, nx_, nu_); }

  /// The start of the next solve: the plan shifted, else `guess` (no plan), with x_0 set to the
  /// measured state x0 at `x0_index`.
  NlpPoint warmStart(const Eigen::VectorXd& guess, Eigen::Index x0_index,
                     const Eigen::VectorXd& x0) const {
    NlpPoint start;
    start.w = has_ ? shifted() : guess;
    start.w.segment(x0_index, x0.size()) = x0;
    return start;
  }
  /// A usable (or recovered) solve's point becomes the plan, age 0.
  void adopt(const NlpPoint& p) {
    point_ = p;
    has_ = true;
    age_ = 0;
  }
  /// After a failed solve: the plan shifted one stage while it lasts (age + 1 < N; true), else
  /// the plan is dropped (false: the controller brakes, and its messages carry no plan).
  bool shiftAfterFailure() {
    if (has_ && age_ + 1 < horizon_) {
      point_.w = shifted();
      ++age_;
      return true;
    }
    has_ = false;
    return false;
  }
  /// `instants` sampling instants passed without a solve (a stall): the plan ages by as many,
  /// and is dropped when nothing of it is left.
  void elapse(int instants) {
    if (!has_ || instants <= 0) return;
    if (age_ + instants >= horizon_) {
      has_ = false;
      return;
    }
    for (int k = 0; k < instants; ++k) point_.w = shifted();
    age_ += instants;
  }
  void clear() { has_ = false; }

 private:
  int horizon_, nx_, nu_;
  NlpPoint point_;
  bool has_ = false;
  int age_ = 0;
};

/// One sampling instant's solve and the decision on it (agent/fallback.hpp), for an OCP with
/// setRecovery (AgentOcp, CentralizedOcp): solve from `start`; a usable solve (usableSolve)
/// becomes the plan (kNone); else, with ocp.settings().recovery, the recovery solve, whose point
/// becomes the plan when it converged with every hard row held (kRecovery); else the plan shifted
/// one stage while it lasts (kShiftedPlan); else no plan (kBrake). `solve` receives the hard
/// solve's report (with the recovery's time and iterations added), `recovery` the recovery's and
/// `recovery_tried` whether it ran. `after_solve()` runs after each solve (the agent's OCP waits
/// for its background preparation there).
template <class Ocp, class AfterSolve>
FallbackKind solveOrFallBack(NlpSolver& solver, Ocp& ocp, RecedingPlan& plan, const NlpPoint& start,
                             NlpSolveResult& solve, bool& recovery_tried, NlpSolveResult& recovery,
                             AfterSolve&& after_solve) {
  solve = solver.solve(ocp, start);
  after_solve();
  if (usableSolve(solve)) {
    plan.adopt(solve.point);
    return FallbackKind::kNone;
  }
  if (ocp.settings().recovery) {
    // the hard problem has no usable solution (typically: the measured state is outside the
    // tightened set, so every hard solve is infeasible): the same problem from the same start
    // with the state constraints soft, whose plan moves back into the set
    recovery_tried = true;
    recovery = recoverySolve(solver, ocp, start, solve);
    after_solve();
    if (recoveredSolve(recovery)) {
      plan.adopt(recovery.point);
      return FallbackKind::kRecovery;
    }
  }
  return plan.shiftAfterFailure() ? FallbackKind::kShiftedPlan : FallbackKind::kBrake;
}

}  // namespace cotrans
