#include "cotrans/agent/centralized_controller.hpp"

#include <algorithm>
#include <cmath>

namespace cotrans {

CentralizedController::CentralizedController(const TeamModel& team,
                                             const std::vector<CoupledAgentModel>& agents,
                                             const AgentOcpSettings& settings,
                                             std::unique_ptr<NlpSolver> solver,
                                             const std::vector<AgentOcpSettings>& per_agent)
    : ocp_(std::make_unique<CentralizedOcp>(team, agents, settings, per_agent)),
      solver_(std::move(solver)),
      agents_(agents),
      per_agent_(per_agent) {
  for (const CoupledAgentModel& a : agents_) data_.emplace_back(a);
}

CentralizedStepResult CentralizedController::step() {
  CentralizedOcp& ocp = *ocp_;
  const int N = ocp.settings().horizon;
  ocp.updateInputReference();
  NlpPoint start;
  start.w = has_plan_ ? shiftPlan(plan_.w, N, ocp.nX(), ocp.nU()) : ocp.initialGuess();
  start.w.segment(ocp.stateIndex(0), ocp.nX()) = ocp.input().X0;
  CentralizedStepResult r;
  r.solve = solver_->solve(ocp, start);
  const bool usable = usableSolve(r.solve);
  bool recovered = false;
  if (!usable && ocp.settings().recovery) {
    // no usable hard solution: the same problem with the state constraints soft (fallback.hpp)
    r.recovery_tried = true;
    r.recovery = recoverySolve(*solver_, ocp, start, r.solve);
    recovered = recoveredSolve(r.recovery);
  }
  if (usable || recovered) {
    plan_ = recovered ? r.recovery.point : r.solve.point;
    has_plan_ = true;
    plan_age_ = 0;
    r.U = plan_.w.segment(ocp.inputIndex(0), ocp.nU());
    if (recovered) {
      r.fallback = true;
      r.fallback_kind = FallbackKind::kRecovery;
    }
    // the solver honours bounds to its tolerance: project onto the box (and, after a recovery,
    // onto the rate bound around the previous input, hard there to tolerance)
    for (int i = 0; i < ocp.team().agents(); ++i) {
      const AgentOcpSettings& st =
          per_agent_.empty() ? ocp.settings() : per_agent_[static_cast<std::size_t>(i)];
      const Eigen::VectorXd& u_max = st.u_max;
      const int m = ocp.team().m();
      if (recovered && std::isfinite(st.du_max * st.dt))
        for (int c = 0; c < m; ++c) {
          const double prev = ocp.input().U_prev(i * m + c), step = st.du_max * st.dt;
          r.U(i * m + c) = std::clamp(r.U(i * m + c), prev - step, prev + step);
        }
      r.U.segment(i * m, m) = r.U.segment(i * m, m).cwiseMax(-u_max).cwiseMin(u_max);
    }
    return r;
  }
  r.fallback = true;
  if (has_plan_ && plan_age_ + 1 < N) {
    plan_.w = shiftPlan(plan_.w, N, ocp.nX(), ocp.nU());
    ++plan_age_;
    r.U = plan_.w.segment(ocp.inputIndex(0), ocp.nU());
    r.fallback_kind = FallbackKind::kShiftedPlan;
    return r;
  }
  const TeamModel& team = ocp.team();
  const int m = team.m();
  r.U.resize(ocp.nU());
  for (int i = 0; i < team.agents(); ++i) {
    const auto ui = static_cast<std::size_t>(i);
    const AgentOcpSettings& st = per_agent_.empty() ? ocp.settings() : per_agent_[ui];
    const int n = team.robots[ui].nq();
    const Eigen::VectorXd& X0 = ocp.input().X0;
    CoupledAgentData& d = data_[ui];
    computeCoupledTerms(agents_[ui], d, X0.segment(team.stateOffset(i), n),
                        X0.segment(team.stateOffset(i) + n, n));
    const VecT<double> u_g = gravityCompensatingInput(d);
    r.U.segment(i * m, m) =
        brakingInput(u_g, d.grasp.v_O, VecT<double>(ocp.input().U_prev.segment(i * m, m)), st.u_max,
                     st.du_max * st.dt, st.brake_gain);
  }
  r.fallback_kind = FallbackKind::kBrake;
  has_plan_ = false;
  return r;
}

VecJ<double> CentralizedController::plannedConfiguration(int agent, int k) const {
  const TeamModel& team = ocp_->team();
  const int n = team.robots[static_cast<std::size_t>(agent)].nq();
  if (!has_plan_) return ocp_->input().X0.segment(team.stateOffset(agent), n);
  return plan_.w.segment(ocp_->stateIndex(k) + team.stateOffset(agent), n);
}

}  // namespace cotrans
