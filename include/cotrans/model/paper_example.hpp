// The paper's simulation example (Section 5) as model data: three ground vehicles with planar
// 2R arms grasping a plate. Geometry from shared/spec/paper-scenario.md (exact sqrt(2) values);
// masses, inertias and volumes are our documented choices (docs/model.md).
#pragma once

#include <array>

#include "cotrans/model/coupled.hpp"
#include "cotrans/model/team.hpp"

namespace cotrans {

struct PaperExample {
  TeamModel team;
  std::vector<CoupledAgentModel> agents;  ///< each agent's own model (robot, object, grasp, c_i)
  std::vector<VecJ<double>> q_start, q_goal;
  VecT<double> x_O_start, x_O_goal;  ///< [x, y, z, phi]
  Ellipsoid obstacle;                ///< sphere: centre [2.5, -2.2071, 1], radius sqrt(0.2)
  double joint_eps = 0.05;           ///< eps of the joint limits (chosen; the paper gives none)
};

/// Builds the example. `gravity` = false gives the gravity-free variant used by energy tests.
PaperExample makePaperExample(bool gravity = true);

}  // namespace cotrans
