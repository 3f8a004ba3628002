// The centralized NMPC baseline as a controller: one solve per sampling instant for the whole
// team, the same warm start and fallback as the agents' controllers (agent/receding_plan.hpp,
// agent/fallback.hpp).
#pragma once

#include <memory>
#include <vector>

#include "cotrans/agent/fallback.hpp"
#include "cotrans/agent/receding_plan.hpp"
#include "cotrans/ocp/centralized_ocp.hpp"

namespace cotrans {

struct CentralizedStepResult {
  Eigen::VectorXd U;  ///< [u_1; ...; u_N] over the next interval
  /// the hard solve's report; after a recovery solve with its time and iterations added
  NlpSolveResult solve;
  bool recovery_tried = false;  ///< the recovery solve ran (settings.recovery)
  NlpSolveResult recovery;      ///< its report (applied: fallback_kind kRecovery)
  bool fallback = false;
  FallbackKind fallback_kind = FallbackKind::kNone;
};

class CentralizedController {
 public:
  CentralizedController(const TeamModel& team, const std::vector<CoupledAgentModel>& agents,
                        const AgentOcpSettings& settings, std::unique_ptr<NlpSolver> solver,
                        const std::vector<AgentOcpSettings>& per_agent = {});
  CentralizedOcp& ocp() { return *ocp_; }
  /// Solves with ocp().input() filled (X0, U_prev, x_des, obstacles).
  CentralizedStepResult step();
  /// Agent i's planned joint positions at node k (for logs and tests).
  VecJ<double> plannedConfiguration(int agent, int k) const;

 private:
  /// Agent i's settings (the team's when none are given per agent).
  const AgentOcpSettings& settingsOf(int i) const;
  /// The brake of every agent (agent/fallback.hpp: brakingInput) from the measured X0.
  Eigen::VectorXd brakingInputs();

  std::unique_ptr<CentralizedOcp> ocp_;
  std::unique_ptr<NlpSolver> solver_;
  std::vector<CoupledAgentModel> agents_;
  std::vector<CoupledAgentData> data_;
  std::vector<AgentOcpSettings> per_agent_;
  RecedingPlan plan_;
};

}  // namespace cotrans
