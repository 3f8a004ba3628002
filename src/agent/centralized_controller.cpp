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
      per_agent_(per_agent),
      plan_(settings.horizon, ocp_->nX(), ocp_->nU()) {
  for (const CoupledAgentModel& a : agents_) data_.emplace_back(a);
}

CentralizedStepResult CentralizedController::step() {
  CentralizedOcp& ocp = *ocp_;
  ocp.updateInputReference();
  const NlpPoint start = plan_.warmStart(ocp.initialGuess(), ocp.stateIndex(0), ocp.input().X0);
  CentralizedStepResult r;
  r.fallback_kind =
      solveOrFallBack(*solver_, ocp, plan_, start, r.solve, r.recovery_tried, r.recovery, [] {});
  r.fallback = r.fallback_kind != FallbackKind::kNone;
  if (r.fallback_kind == FallbackKind::kBrake) {
    r.U = brakingInputs();
    return r;
  }
  r.U = plan_.w().segment(ocp.inputIndex(0), ocp.nU());
  if (r.fallback_kind == FallbackKind::kShiftedPlan) return r;
  // the solver honours bounds to its tolerance: project onto the box (and, after a recovery,
  // onto the rate bound around the previous input, hard there to tolerance)
  const bool recovered = r.fallback_kind == FallbackKind::kRecovery;
  const int m = ocp.team().m();
  for (int i = 0; i < ocp.team().agents(); ++i) {
    const AgentOcpSettings& st = settingsOf(i);
    if (recovered && std::isfinite(st.du_max * st.dt))
      for (int c = 0; c < m; ++c) {
        const double prev = ocp.input().U_prev(i * m + c), step = st.du_max * st.dt;
        r.U(i * m + c) = std::clamp(r.U(i * m + c), prev - step, prev + step);
      }
    r.U.segment(i * m, m) = r.U.segment(i * m, m).cwiseMax(-st.u_max).cwiseMin(st.u_max);
  }
  return r;
}

const AgentOcpSettings& CentralizedController::settingsOf(int i) const {
  return per_agent_.empty() ? ocp_->settings() : per_agent_[static_cast<std::size_t>(i)];
}

Eigen::VectorXd CentralizedController::brakingInputs() {
  // no plan left: each agent brakes about its gravity load, within its bounds
  CentralizedOcp& ocp = *ocp_;
  const TeamModel& team = ocp.team();
  const int m = team.m();
  const Eigen::VectorXd& X0 = ocp.input().X0;
  Eigen::VectorXd U(ocp.nU());
  for (int i = 0; i < team.agents(); ++i) {
    const auto ui = static_cast<std::size_t>(i);
    const AgentOcpSettings& st = settingsOf(i);
    const int n = team.robots[ui].nq();
    CoupledAgentData& d = data_[ui];
    computeCoupledTerms(agents_[ui], d, X0.segment(team.stateOffset(i), n),
                        X0.segment(team.stateOffset(i) + n, n));
    U.segment(i * m, m) = brakingInput(gravityCompensatingInput(d), d.grasp.v_O,
                                       VecT<double>(ocp.input().U_prev.segment(i * m, m)), st.u_max,
                                       st.du_max * st.dt, st.brake_gain);
  }
  return U;
}

VecJ<double> CentralizedController::plannedConfiguration(int agent, int k) const {
  const TeamModel& team = ocp_->team();
  const int n = team.robots[static_cast<std::size_t>(agent)].nq();
  if (!plan_.has()) return ocp_->input().X0.segment(team.stateOffset(agent), n);
  return plan_.w().segment(ocp_->stateIndex(k) + team.stateOffset(agent), n);
}

}  // namespace cotrans
