#include "cotrans/agent/team_task.hpp"

#include <stdexcept>
#include <string>

namespace cotrans {

TeamTask::TeamTask(TransportProblem problem, std::vector<AgentOcpSettings> settings,
                   ControllerSpec controller)
    : problem_(std::move(problem)),
      settings_(std::move(settings)),
      controller_(std::move(controller)) {
  if (static_cast<int>(settings_.size()) != problem_.numAgents())
    throw std::invalid_argument("TeamTask: " + std::to_string(settings_.size()) +
                                " agent settings for " + std::to_string(problem_.numAgents()) +
                                " agents");
}

}  // namespace cotrans
