// A complete scenario: the team (plant), each agent's controller model and OCP settings, start,
// goal, obstacles, timing and solver options. Built in code (paperScenario) or, later, loaded
// from YAML.
#pragma once

#include <string>
#include <vector>

#include "cotrans/model/team.hpp"
#include "cotrans/ocp/agent_ocp.hpp"

namespace cotrans {

struct Scenario {
  std::string name = "paper";
  TeamModel team;                         ///< the plant's ground truth
  std::vector<CoupledAgentModel> agents;  ///< agent i's own model (robot, object, grasp, c_i)
  std::vector<VecJ<double>> q0;           ///< start configurations
  VecT<double> x_des;                     ///< goal pose of the object
  std::vector<Ellipsoid> obstacles;
  double dt = 0.1;            ///< sampling period h
  double duration = 60.0;     ///< simulated time
  double plant_dt = 1e-3;     ///< plant RK4 step
  AgentOcpSettings leader;    ///< leader OCP (agent 0)
  AgentOcpSettings follower;  ///< follower OCPs (agents 1..N-1)
  NlpSolverSettings solver;
  double converged_position = 1e-2;     ///< m
  double converged_orientation = 1e-2;  ///< rad
};

/// The paper's Section 5 example with our documented choices (docs/model.md).
Scenario paperScenario();

}  // namespace cotrans
