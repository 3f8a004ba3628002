// What an NMPC applies when its solve fails: the documented safe fallback shared by the agents'
// controllers and the centralized baseline.
//
//  0. Recovery (AgentOcpSettings::recovery, opt-in; not in the paper): the same problem
//     solved again from the same start with the state constraints the state is outside of soft
//     at the nodes k >= 1 (exact L1 penalties, AgentOcp::setRecovery): its plan moves the state
//     back into the tightened set, and its first input is applied when that solve converged
//     (recoveredSolve), with the input box and every rate bound kept hard. A state outside the
//     tightened set (after a disturbance, a model error, a start outside it) makes every hard solve
//     infeasible; without recovery the agent would run on its old plan, then brake.
//  1. The previous plan, shifted one stage per failed sample, while it lasts: it satisfied
//     every constraint of the controller's model when it was computed (recursive feasibility).
//  2. After that, braking: a damping wrench about the gravity-compensating input,
//       u = u_g - brake_gain v_O,
//     clipped to |u| <= u_max and to the input-rate bound around the previous input. Damping
//     about the gravity load takes energy out of the team (the object slows down and the
//     team comes to rest) instead of holding an input that was planned for a state that no
//     longer exists. The agent's brake then passes the safety filter (nearestSafeInput,
//     AgentController::safeBrake): changed as little as possible so that the one-step
//     prediction of every state constraint (clearances, joint and speed bounds, det(J J^T)) is
//     no worse than its bound.
#pragma once

#include <Eigen/Core>

#include "cotrans/common/types.hpp"
#include "cotrans/solver/nlp.hpp"

namespace cotrans {

enum class FallbackKind { kNone, kShiftedPlan, kBrake, kRecovery };

/// A solve's point is applied when the solver reports solved, acceptable or the iteration limit
/// and the point violates no hard constraint or bound by more than the solver's
/// violation_tolerance (1e-6 for Ipopt and the full SQP; SqpSettings::rti_violation_tolerance for
/// a real-time iterate, which does not converge per sample) and no hard bound or inequality row
/// by more than its inequality_tolerance (a real-time iterate:
/// SqpSettings::rti_inequality_tolerance). Rows the OCP softens in every solve
/// (AgentOcpSettings::soft_follower_inputs) may be violated; without soft rows hard_violation is
/// constraint_violation (which a solver that knows no soft rows may be alone to set).
inline bool usableSolve(const NlpSolveResult& r) {
  const double hard = r.soft_violation > 0.0 ? r.hard_violation : r.constraint_violation;
  return (r.ok() || r.status == SolveStatus::kMaxIterations) && hard <= r.violation_tolerance &&
         r.inequality_violation <= r.inequality_tolerance;
}
/// A recovery solve's point (soft rows and bounds, Nlp::softPenalties) is applied when the
/// solver converged (solved or acceptable), every hard row and bound holds to
/// violation_tolerance (hard_violation: the dynamics, the initial state, the input box, the rate
/// rows of stage 0) and the hard inequalities to inequality_tolerance; the softened ones may be
/// violated (soft_violation).
inline bool recoveredSolve(const NlpSolveResult& r) {
  return r.ok() && r.hard_violation <= r.violation_tolerance &&
         r.inequality_violation <= r.inequality_tolerance;
}

/// The recovery solve of an OCP whose hard solve `hard` was not usable: `ocp` (AgentOcp or
/// CentralizedOcp) in recovery mode for one solve from `start`, back in hard mode afterwards, also
/// when the solver throws. Its time and iterations are added to `hard`, the sample's solve.
template <class Ocp>
NlpSolveResult recoverySolve(NlpSolver& solver, Ocp& ocp, const NlpPoint& start,
                             NlpSolveResult& hard) {
  struct HardAgain {
    Ocp& ocp;
    ~HardAgain() { ocp.setRecovery(false); }
  } guard{ocp};
  ocp.setRecovery(true);
  NlpSolveResult r = solver.solve(ocp, start);
  hard.solve_time_s += r.solve_time_s;
  hard.iterations += r.iterations;
  hard.qp_iterations += r.qp_iterations;
  return r;
}
const char* toString(FallbackKind k);

/// Shifts a multiple-shooting plan w = [x_0, u_0, ..., u_{N-1}, x_N, (extra)] by one stage:
/// [x_1, u_1, ..., x_N, u_{N-1}, x_N]; trailing extra variables are kept.
Eigen::VectorXd shiftPlan(const Eigen::VectorXd& w, int horizon, int nx, int nu);

/// u within the input set U_i around u_prev, the input applied last: each component clipped to
/// the rate bound u_prev +- rate_step (when finite), then to the box |u| <= u_max. A no-op along a
/// plan applied in sequence; a clip where another input was applied meanwhile (the plant's plan
/// keeper, a plan that replaces the one followed, the offset-free compensation).
VecT<double> withinInputSet(VecT<double> u, const VecT<double>& u_prev,
                            const Eigen::VectorXd& u_max, double rate_step);

/// The braking input of one agent (see above): u_g the gravity-compensating wrench, v_O the
/// object velocity this agent measures, u_prev the previous input, rate_step = h du_max.
VecT<double> brakingInput(const VecT<double>& u_g, const VecT<double>& v_O,
                          const VecT<double>& u_prev, const Eigen::VectorXd& u_max,
                          double rate_step, double brake_gain);

/// The safety filter of the brake (not in the paper): the input u = u_b + du nearest the braking
/// input u_b, min |du|^2, subject to linear rows C du <= d (the one-step prediction of every state
/// constraint, see AgentController) and the box lo <= u <= hi, by Hildreth's dual coordinate
/// ascent (at most `sweeps` sweeps over the rows). Returns the box-clipped result; `violation`
/// receives its largest row violation max_i (C_i du - d_i)^+ / |C_i| (0: every row holds), and
/// `brake_violation` the same for du = 0 (the unfiltered brake).
VecT<double> nearestSafeInput(const Eigen::MatrixXd& C, const Eigen::VectorXd& d,
                              const VecT<double>& u_b, const VecT<double>& lo,
                              const VecT<double>& hi, int sweeps, double& violation,
                              double& brake_violation);

}  // namespace cotrans
