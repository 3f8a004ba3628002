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
      data_(std::make_unique<CoupledAgentData>(model)),
      plan_(settings.horizon, ocp_->model().nx(), ocp_->model().m()) {
  // predictBrake's nodes: inline vectors, so braking allocates nothing after this
  brake_states_.reserve(static_cast<std::size_t>(settings.horizon + 1));
}

VecT<double> AgentController::brakeInput() {
  // no plan left: brake about the gravity load, within the bounds
  AgentOcp& ocp = *ocp_;
  const int n = ocp.model().nq();
  const VecX<double>& x0 = ocp.input().x0;
  computeCoupledTerms(ocp.model(), *data_, x0.head(n), x0.tail(n));
  const AgentOcpSettings& st = ocp.settings();
  const VecT<double> u_g = gravityCompensatingInput(*data_);
  plan_.clear();  // the next solve starts from the measured state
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

void AgentController::predictBrake() {
  AgentOcp& ocp = *ocp_;
  const int n = ocp.model().nq(), N = ocp.settings().horizon;
  const double h = ocp.settings().dt;
  brake_states_.resize(static_cast<std::size_t>(N + 1));
  const VecX<double>& x0 = ocp.input().x0;
  for (int k = 0; k <= N; ++k) {
    // qd_k = (1 - k/N) qd_0, q_k = q_0 + (k - k^2/(2N)) h qd_0: the integral of that speed
    const double fv = 1.0 - static_cast<double>(k) / N;
    const double fq = (k - 0.5 * k * k / static_cast<double>(N)) * h;
    VecX<double> x(2 * n);
    x.head(n) = x0.head(n) + fq * x0.tail(n);
    x.tail(n) = fv * x0.tail(n);
    brake_states_[static_cast<std::size_t>(k)] = std::move(x);
  }
}

AgentStepResult AgentController::brake() {
  AgentStepResult r;
  r.fallback = true;
  r.fallback_kind = FallbackKind::kBrake;
  r.u = brakeInput();
  predictBrake();
  return r;
}

AgentStepResult AgentController::step() {
  AgentOcp& ocp = *ocp_;
  const int m = ocp.model().m();
  const AgentOcpSettings& st = ocp.settings();
  ocp.updateInputReference();
  const NlpPoint start = plan_.warmStart(ocp.initialGuess(), ocp.stateIndex(0), ocp.input().x0);
  AgentStepResult r;
  bool first = true;
  const auto after_solve = [&] {
    ocp.finishPrefetch();  // (a solver that evaluated nothing has not waited for it)
    if (first) r.prefetch_time_s = ocp.prefetchSeconds();
    r.prefetched_stages += ocp.takePrefetchHits();  // a recovery's start is the hard solve's
    first = false;
  };
  r.fallback_kind = solveOrFallBack(*solver_, ocp, plan_, start, r.solve, r.recovery_tried,
                                    r.recovery, after_solve);
  r.fallback = r.fallback_kind != FallbackKind::kNone;
  const VecT<double> u_plan =
      plan_.has() ? VecT<double>(plan_.w().segment(ocp.inputIndex(0), m)) : VecT<double>::Zero(m);
  switch (r.fallback_kind) {
    case FallbackKind::kNone:
      // the solver honours bounds to its tolerance (1e-8 relative): project onto the box
      r.u = u_plan.cwiseMax(-st.u_max).cwiseMin(st.u_max);
      break;
    case FallbackKind::kRecovery:
      // and onto the rate bound around the applied input (hard in recovery, to tolerance)
    case FallbackKind::kShiftedPlan:
      // within U_i around the input applied last: a no-op while the plan was applied in
      // sequence, a clip when the plant applied another input (its plan keeper)
      r.u = withinInputSet(u_plan, ocp.input().u_prev, st.u_max, st.du_max * st.dt);
      break;
    case FallbackKind::kBrake:
      r.u = safeBrake(brakeInput());
      break;
  }
  if (r.fallback_kind == FallbackKind::kBrake)
    predictBrake();
  else
    brake_states_.clear();
  const bool usable = r.fallback_kind == FallbackKind::kNone;
  const bool recovered = r.fallback_kind == FallbackKind::kRecovery;
  // the next warm start is this plan shifted, with the measured x_0: its stages 1..N-1 are known
  if (plan_.has() && st.prefetch) ocp.prefetchDynamics(plan_.shifted(), 1);
  if (st.role == AgentRole::kFollower && plan_.has()) {
    const int n = ocp.model().nq();
    CoupledAgentData& d = *data_;
    for (int k = 1; k <= ocp.settings().horizon; ++k) {
      const VecX<double> x = plan_.w().segment(ocp.stateIndex(k), 2 * n);
      computeCoupledTerms(ocp.model(), d, x.head(n), x.tail(n));
      const VecT<double> dx = objectTaskError(ocp.model().object.task, d.grasp.x_O,
                                              ocp.input().ref_x_O[static_cast<std::size_t>(k)]);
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
  if (!plan_.has()) return inputs;
  const AgentOcp& ocp = *ocp_;
  const int m = ocp.model().m();
  const Eigen::VectorXd& u_max = ocp.settings().u_max;
  for (int k = 0; k + plan_.age() < ocp.settings().horizon; ++k)
    inputs.push_back(
        VecT<double>(plan_.w().segment(ocp.inputIndex(k), m)).cwiseMax(-u_max).cwiseMin(u_max));
  return inputs;
}

void AgentController::elapse(int instants) {
  plan_.elapse(instants);
  if (instants > 0) brake_states_.clear();  // a stale braking motion: x_0 held, as without one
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
    const VecX<double> x = plan_.has() ? VecX<double>(plan_.w().segment(ocp.stateIndex(k), 2 * n))
                           : brake_states_.empty() ? ocp.input().x0
                                                   : brake_states_[static_cast<std::size_t>(k)];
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
