#include "cotrans/agent/centralized_controller.hpp"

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
  if (usable) {
    plan_ = r.solve.point;
    has_plan_ = true;
    plan_age_ = 0;
    r.U = plan_.w.segment(ocp.inputIndex(0), ocp.nU());
    // the solver honours bounds to its tolerance: project onto the box
    for (int i = 0; i < ocp.team().agents(); ++i) {
      const Eigen::VectorXd& u_max =
          per_agent_.empty() ? ocp.settings().u_max : per_agent_[static_cast<std::size_t>(i)].u_max;
      const int m = ocp.team().m();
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
    const VecT<double> u_g = d.grasp.J_Oi.transpose().lu().solve(d.gt);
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
