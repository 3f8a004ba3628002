// What the paper's agents know of their task (Section 4): the transport problem (the team's
// models, the goal, the obstacles: problem/transport_problem.hpp), the FHOCP settings of every
// agent (each agent needs the others' for its priorities and a failover's takeover), and the
// controllers' options. An immutable value an agent owns (shared among the agents of one
// process): DecentralizedAgent and the team configuration's functions read nothing else. The sim
// layer's Scenario makes one (Scenario::teamTask).
#pragma once

#include <memory>
#include <utility>
#include <vector>

#include "cotrans/agent/controller_settings.hpp"
#include "cotrans/problem/transport_problem.hpp"

namespace cotrans {

class TeamTask {
 public:
  /// `settings`: one per agent of `problem` (agent 0 the leader); throws std::invalid_argument
  /// when the count differs.
  TeamTask(TransportProblem problem, std::vector<AgentOcpSettings> settings,
           ControllerSpec controller);

  const TransportProblem& problem() const { return problem_; }
  /// the robots, grasps and object
  const TeamModel& team() const { return problem_.team(); }
  /// agent i's own model (robot, object, grasp, c_i)
  const std::vector<CoupledAgentModel>& agents() const { return problem_.agents(); }
  int numAgents() const { return problem_.numAgents(); }
  const std::vector<VecJ<double>>& q0() const { return problem_.q0(); }
  const VecT<double>& x_des() const { return problem_.x_des(); }
  const std::vector<Ellipsoid>& obstacles() const { return problem_.obstacles(); }
  double dt() const { return problem_.dt(); }
  const std::vector<AgentOcpSettings>& agentSettings() const { return settings_; }
  const AgentOcpSettings& settingsOf(int i) const {
    return settings_.at(static_cast<std::size_t>(i));
  }
  const ControllerSpec& controller() const { return controller_; }

 private:
  TransportProblem problem_;
  std::vector<AgentOcpSettings> settings_;
  ControllerSpec controller_;
};

}  // namespace cotrans
