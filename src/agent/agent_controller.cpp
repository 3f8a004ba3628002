#include "cotrans/agent/agent_controller.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <vector>

namespace cotrans {

AgentController::AgentController(int id, const CoupledAgentModel& model,
                                 const AgentOcpSettings& settings,
                                 std::unique_ptr<NlpSolver> solver, WorkerPool& pool)
    : id_(id),
      ocp_(std::make_unique<AgentOcp>(model, settings, pool)),
      solver_(std::move(solver)),
      data_(std::make_unique<CoupledAgentData>(model)) {}

namespace {

Eigen::VectorXd shifted(const AgentOcp& ocp, const Eigen::VectorXd& w) {
  return shiftPlan(w, ocp.settings().horizon, ocp.model().nx(), ocp.model().m());
}

}  // namespace

VecT<double> AgentController::brakeInput() {
  // no plan left: brake about the gravity load, within the bounds
  AgentOcp& ocp = *ocp_;
  const int n = ocp.model().nq();
  const VecX<double>& x0 = ocp.input().x0;
  computeCoupledTerms(ocp.model(), *data_, x0.head(n), x0.tail(n));
  const AgentOcpSettings& st = ocp.settings();
  const VecT<double> u_g = gravityCompensatingInput(*data_);
  has_plan_ = false;  // the next solve starts from the measured state
  return cotrans::brakingInput(u_g, data_->grasp.v_O, ocp.input().u_prev, st.u_max,
                               st.du_max * st.dt, st.brake_gain);
}

VecT<double> AgentController::safeBrake(const VecT<double>& u_b) {
  try {
    return filteredBrake(u_b);
  } catch (const std::invalid_argument&) {
    return u_b;  // the problem's data are incomplete (a caller that filled only x0, u_prev)
  }
}

VecT<double> AgentController::filteredBrake(const VecT<double>& u_b) {
  // a fallback: it may allocate (the solve has failed, the sample's budget is the brake's)
  AgentOcp& ocp = *ocp_;
  const int nx = ocp.model().nx(), m = ocp.model().m();
  const AgentOcpSettings& st = ocp.settings();
  const VecX<double> x0 = ocp.input().x0;
  Eigen::VectorXd w = ocp.initialGuess();  // every node at x_0
  Eigen::VectorXd wl, wh, gl, gh, g0, g1, vals;
  ocp.bounds(wl, wh, gl, gh);
  ocp.constraints(w, g0);  // node 1's rows at x_0: the present
  const VecX<double> x1 = ocp.integrate(x0, u_b);
  Eigen::MatrixXd A, B;
  ocp.stageJacobians(x0, u_b, A, B);
  w.segment(ocp.stateIndex(1), nx) = x1;
  w.segment(ocp.inputIndex(0), m) = u_b;
  ocp.constraints(w, g1);
  std::vector<int> rows, cols;
  ocp.jacobianStructure(rows, cols);
  ocp.jacobianValues(w, vals);
  if (!g0.allFinite() || !g1.allFinite() || !vals.allFinite() || !B.allFinite()) return u_b;
  const int r0 = ocp.pathRow(1), np = ocp.pathConstraintsPerNode(), c0 = ocp.stateIndex(1);
  Eigen::MatrixXd J1 = Eigen::MatrixXd::Zero(np, nx);
  for (std::size_t e = 0; e < rows.size(); ++e)
    if (rows[e] >= r0 && rows[e] < r0 + np && cols[e] >= c0 && cols[e] < c0 + nx)
      J1(rows[e] - r0, cols[e] - c0) += vals(static_cast<Eigen::Index>(e));
  const Eigen::MatrixXd G = J1 * B;  // d (node 1's rows) / du
  // rows C du <= d: each finite side of a path row and of a state bound of node 1, its target
  // the bound, or the present value where the present is already outside
  std::vector<Eigen::VectorXd> Cr;
  std::vector<double> dr;
  auto side = [&](const Eigen::VectorXd& grad, double value, double now, double lo, double hi) {
    if (std::isfinite(lo)) {  // value + grad du >= min(lo, now)
      Cr.push_back(-grad);
      dr.push_back(value - std::min(lo, now));
    }
    if (std::isfinite(hi)) {  // value + grad du <= max(hi, now)
      Cr.push_back(grad);
      dr.push_back(std::max(hi, now) - value);
    }
  };
  for (int p = 0; p < np; ++p)
    side(G.row(p).transpose(), g1(r0 + p), g0(r0 + p), gl(r0 + p), gh(r0 + p));
  for (int i = 0; i < nx; ++i) side(B.row(i).transpose(), x1(i), x0(i), wl(c0 + i), wh(c0 + i));
  Eigen::MatrixXd C(static_cast<Eigen::Index>(Cr.size()), m);
  Eigen::VectorXd d(static_cast<Eigen::Index>(dr.size()));
  for (std::size_t i = 0; i < Cr.size(); ++i) {
    C.row(static_cast<Eigen::Index>(i)) = Cr[i].transpose();
    d(static_cast<Eigen::Index>(i)) = dr[i];
  }
  // the input box and the rate bound around the input applied last
  const VecT<double>& u_prev = ocp.input().u_prev;
  const double step = st.du_max * st.dt;
  VecT<double> lo(m), hi(m);
  for (int c = 0; c < m; ++c) {
    lo(c) = -st.u_max(c);
    hi(c) = st.u_max(c);
    if (std::isfinite(step)) {
      lo(c) = std::max(lo(c), u_prev(c) - step);
      hi(c) = std::min(hi(c), u_prev(c) + step);
    }
    if (lo(c) > hi(c)) return u_b;  // u_prev outside the box: the brake's own clipping
  }
  double violation = 0.0, brake_violation = 0.0;
  const VecT<double> u = nearestSafeInput(C, d, u_b, lo, hi, 200, violation, brake_violation);
  if (!(brake_violation > 0.0) || !(violation < brake_violation)) return u_b;
  return u;
}

AgentStepResult AgentController::brake() {
  AgentStepResult r;
  r.fallback = true;
  r.fallback_kind = FallbackKind::kBrake;
  r.u = brakeInput();
  return r;
}

AgentStepResult AgentController::step() {
  AgentOcp& ocp = *ocp_;
  const int m = ocp.model().m();
  ocp.updateInputReference();
  NlpPoint start;
  if (has_plan_) {
    start.w = shifted(ocp, plan_.w);
  } else {
    start.w = ocp.initialGuess();
  }
  start.w.segment(ocp.stateIndex(0), ocp.inputIndex(0)) = ocp.input().x0;
  AgentStepResult r;
  r.solve = solver_->solve(ocp, start);
  ocp.finishPrefetch();  // (a solver that evaluated nothing has not waited for it)
  r.prefetch_time_s = ocp.prefetchSeconds();
  r.prefetched_stages = ocp.takePrefetchHits();
  const bool usable = usableSolve(r.solve);
  bool recovered = false;
  if (!usable && ocp.settings().recovery) {
    // the hard problem has no usable solution (typically: the measured state is outside the
    // tightened set, so every hard solve is infeasible): the same problem from the same start
    // with the state constraints soft, whose plan moves back into the set
    r.recovery_tried = true;
    r.recovery = recoverySolve(*solver_, ocp, start, r.solve);
    ocp.finishPrefetch();
    r.prefetched_stages += ocp.takePrefetchHits();  // its start is the hard solve's
    recovered = recoveredSolve(r.recovery);
  }
  if (usable || recovered) {
    plan_ = recovered ? r.recovery.point : r.solve.point;
    has_plan_ = true;
    plan_age_ = 0;
    // the solver honours bounds to its tolerance (1e-8 relative): project onto the box
    const AgentOcpSettings& st = ocp.settings();
    r.u = plan_.w.segment(ocp.inputIndex(0), m);
    if (recovered) {
      // and onto the rate bound around the applied input (hard in recovery, to tolerance)
      r.fallback = true;
      r.fallback_kind = FallbackKind::kRecovery;
      r.u = withinInputSet(r.u, ocp.input().u_prev, st.u_max, st.du_max * st.dt);
    } else {
      r.u = r.u.cwiseMax(-st.u_max).cwiseMin(st.u_max);
    }
  } else {
    r.fallback = true;
    if (has_plan_ && plan_age_ + 1 < ocp.settings().horizon) {
      plan_.w = shifted(ocp, plan_.w);
      ++plan_age_;
      // within U_i around the input applied last: a no-op while the plan was applied in
      // sequence, a clip when the plant applied another input (its plan keeper)
      const AgentOcpSettings& st = ocp.settings();
      r.u = withinInputSet(plan_.w.segment(ocp.inputIndex(0), m), ocp.input().u_prev, st.u_max,
                           st.du_max * st.dt);
      r.fallback_kind = FallbackKind::kShiftedPlan;
    } else {
      r.u = safeBrake(brakeInput());
      r.fallback_kind = FallbackKind::kBrake;
    }
  }
  // the next warm start is this plan shifted, with the measured x_0: its stages 1..N-1 are known
  if (has_plan_ && ocp.settings().prefetch) ocp.prefetchDynamics(shifted(ocp, plan_.w), 1);
  if (ocp.settings().role == AgentRole::kFollower && has_plan_) {
    const int n = ocp.model().nq();
    CoupledAgentData& d = *data_;
    for (int k = 1; k <= ocp.settings().horizon; ++k) {
      const VecX<double> x = plan_.w.segment(ocp.stateIndex(k), 2 * n);
      computeCoupledTerms(ocp.model(), d, x.head(n), x.tail(n));
      VecT<double> dx = d.grasp.x_O - ocp.input().ref_x_O[static_cast<std::size_t>(k)];
      for (int c = 0; c < m; ++c)
        if (static_cast<int>(ocp.model().object.task[static_cast<std::size_t>(c)]) >= 3)
          dx(c) = wrapAngle(dx(c));
      r.tracking_residual = std::max(
          r.tracking_residual,
          dx.norm() + (d.grasp.v_O - ocp.input().ref_v_O[static_cast<std::size_t>(k)]).norm());
    }
    r.leader_plan_infeasible =
        (usable || recovered) && r.tracking_residual > ocp.settings().track_tolerance;
  }
  return r;
}

std::vector<VecT<double>> AgentController::plannedInputs() const {
  std::vector<VecT<double>> inputs;
  if (!has_plan_) return inputs;
  const AgentOcp& ocp = *ocp_;
  const int m = ocp.model().m();
  const Eigen::VectorXd& u_max = ocp.settings().u_max;
  for (int k = 0; k + plan_age_ < ocp.settings().horizon; ++k)
    inputs.push_back(
        VecT<double>(plan_.w.segment(ocp.inputIndex(k), m)).cwiseMax(-u_max).cwiseMin(u_max));
  return inputs;
}

void AgentController::elapse(int instants) {
  if (!has_plan_ || instants <= 0) return;
  const int horizon = ocp_->settings().horizon;
  if (plan_age_ + instants >= horizon) {
    has_plan_ = false;  // nothing of it is left: the next solve starts from the measured state
    return;
  }
  for (int k = 0; k < instants; ++k) plan_.w = shifted(*ocp_, plan_.w);
  plan_age_ += instants;
}

Prediction AgentController::prediction(int sample, double stamp) {
  AgentOcp& ocp = *ocp_;
  const int n = ocp.model().nq();
  Prediction p;
  p.sender = id_;
  p.sequence = sequence_++;
  p.sample = sample;
  p.stamp = stamp;
  CoupledAgentData& d = *data_;
  for (int k = 0; k <= ocp.settings().horizon; ++k) {
    const VecX<double> x =
        has_plan_ ? VecX<double>(plan_.w.segment(ocp.stateIndex(k), 2 * n)) : ocp.input().x0;
    p.q_hat.push_back(x.head(n));
    p.qd_hat.push_back(x.tail(n));
    if (ocp.settings().role == AgentRole::kLeader) {
      computeCoupledTerms(ocp.model(), d, x.head(n), x.tail(n));
      p.x_O.push_back(d.grasp.x_O);
      p.v_O.push_back(d.grasp.v_O);
    }
  }
  return p;
}

}  // namespace cotrans
