// Tests only: write access to a built scenario's models, for states that no valid scenario has
// (a plant whose bounds differ from the controllers' models, a start inside an obstacle, a
// joint past its limit), which the constraint monitor and the plant must still report right.
// The library's users build variants from an edited spec() (Scenario::edited).
#pragma once

#include <vector>

#include "cotrans/sim/scenario.hpp"

namespace cotrans {

struct ScenarioTestAccess {
  /// the plant's ground truth (the controllers' agent models are apart: agents())
  static TeamModel& team(Scenario& s) { return s.problem_.team_; }
  static std::vector<CoupledAgentModel>& agents(Scenario& s) { return s.problem_.agents_; }
  /// the run's length, kept apart from the models above (edited() would build them again)
  static double& duration(Scenario& s) { return s.spec_.duration; }
  static std::vector<Ellipsoid>& obstacles(Scenario& s) { return s.problem_.spec_.obstacles; }
};

}  // namespace cotrans
