// A scenario: a transport problem (problem/transport_problem.hpp), the controllers' options
// (agent/controller_settings.hpp), the solver's, the plant's and the run's length: everything a
// scenario file describes (docs/scenario-format.md).
//
// ScenarioSpec is the plain description, with every default filled in; io/scenario_yaml.hpp
// reads and writes it. buildScenario validates it once, in named steps (the problem, the
// controllers', solver's, plant's and run's fields, the agents' OCP settings), into the
// immutable Scenario. To change a built scenario, edit its spec() and build again.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "cotrans/agent/controller_settings.hpp"
#include "cotrans/agent/team_task.hpp"
#include "cotrans/model/mismatch.hpp"
#include "cotrans/problem/transport_problem.hpp"
#include "cotrans/solver/nlp.hpp"

namespace cotrans {

/// The plant a scenario runs on (docs/plants.md). The controllers never see these values: they
/// keep the scenario's models and get only the (noisy) measured state.
struct PlantSpec {
  std::string type = "rk4";  ///< "rk4" (our closed-chain model) or "mujoco"
  /// MuJoCo weld equalities (the grasps): solref (time constant s, damping ratio), solimp
  Eigen::Vector2d weld_solref = Eigen::Vector2d(0.002, 1.0);
  Eigen::Vector3d weld_solimp = Eigen::Vector3d(0.9999, 0.9999, 0.001);
  /// MuJoCo plant: longest MuJoCo step; each plant_dt is split into equal MuJoCo steps of at
  /// most this (the welds' solref time constant needs steps well below it)
  double mujoco_timestep = 1e-3;
  double joint_damping = 0.0;   ///< viscous, every joint (N m s/rad, N s/m); both plants
  double joint_friction = 0.0;  ///< dry friction, every joint (N m, N); MuJoCo only
  ModelMismatch mismatch;       ///< plant masses and inertias; mismatch.seed is `seed`
  double noise_q = 0.0;         ///< std of the measurement noise on q (m, rad)
  double noise_qd = 0.0;        ///< std of the measurement noise on qd (m/s, rad/s)
  std::uint32_t seed = 1;       ///< mismatch draws and measurement noise
};

/// The plain description of a scenario: the values of a scenario file. The problem's fields are
/// its base (ProblemSpec), the run's are the members here.
struct ScenarioSpec : ProblemSpec {
  double duration = 60.0;  ///< simulated time
  double plant_dt = 1e-3;  ///< plant step: RK4 step, and every constraint checked after it
  ControllerSpec controller;
  NlpSolverSettings solver;
  PlantSpec plant;
};

/// A validated scenario. Immutable: built once by buildScenario.
class Scenario {
 public:
  /// An empty scenario (no agents), to be assigned a built one.
  Scenario() = default;
  /// the description it was built from
  const ScenarioSpec& spec() const { return spec_; }
  const TransportProblem& problem() const { return problem_; }
  const std::string& name() const { return spec_.name; }
  /// where it was loaded from (a file name), for messages
  const std::string& source() const { return problem_.source(); }
  /// the plant's ground truth: robots, grasps, object
  const TeamModel& team() const { return problem_.team(); }
  /// agent i's own model (robot, object, grasp, c_i)
  const std::vector<CoupledAgentModel>& agents() const { return problem_.agents(); }
  int numAgents() const { return problem_.numAgents(); }
  const std::vector<VecJ<double>>& q0() const { return problem_.q0(); }
  const VecT<double>& x_des() const { return problem_.x_des(); }
  const std::vector<Ellipsoid>& obstacles() const { return problem_.obstacles(); }
  double dt() const { return spec_.dt; }  ///< sampling period h
  double duration() const { return spec_.duration; }
  double plant_dt() const { return spec_.plant_dt; }
  const NlpSolverSettings& solver() const { return spec_.solver; }
  double converged_position() const { return spec_.converged_position; }
  double converged_orientation() const { return spec_.converged_orientation; }
  /// OCP settings of every agent (agent 0 the leader); the constraint counts (other agents'
  /// volumes) differ between agents when the robots differ.
  const std::vector<AgentOcpSettings>& agentSettings() const { return agent_settings_; }
  /// OCP settings of agent i
  const AgentOcpSettings& settingsOf(int i) const {
    return agent_settings_.at(static_cast<std::size_t>(i));
  }

  /// What the agents need of the scenario (agent/team_task.hpp): its problem, every agent's
  /// OCP settings and the controller options, as an immutable value for DecentralizedAgent.
  /// Made anew at each call (a copy of the models).
  std::shared_ptr<const TeamTask> teamTask() const;

  /// The same scenario with other OCP settings (one per agent, with the dimensions and counts of
  /// this scenario's): for what a scenario file does not describe (tests, tools). Throws
  /// std::invalid_argument when the count or a dimension differs.
  Scenario withAgentSettings(std::vector<AgentOcpSettings> settings) const;
  /// The same scenario with agent settings edited by `edit(i, settings_i)` for every agent i.
  template <class Edit>
  Scenario withAgentSettingsEdited(Edit&& edit) const {
    std::vector<AgentOcpSettings> s = agent_settings_;
    for (std::size_t i = 0; i < s.size(); ++i) edit(static_cast<int>(i), s[i]);
    return withAgentSettings(std::move(s));
  }
  /// The scenario of this one's description edited by `edit(spec)`: built and validated again
  /// (throws ScenarioError naming source() and the field).
  template <class Edit>
  Scenario edited(Edit&& edit) const;

 private:
  friend Scenario buildScenario(const ScenarioSpec&, const std::string&);
  /// tests only (tests/scenario_access.hpp): states no valid scenario has, e.g. a plant whose
  /// bounds differ from the controllers' models, or a start inside an obstacle
  friend struct ScenarioTestAccess;
  ScenarioSpec spec_;
  TransportProblem problem_;
  std::vector<AgentOcpSettings> agent_settings_;
};

/// Validates a description and builds the scenario; throws ScenarioError naming `source` and
/// the field.
Scenario buildScenario(const ScenarioSpec& spec, const std::string& source);

template <class Edit>
Scenario Scenario::edited(Edit&& edit) const {
  ScenarioSpec s = spec_;
  edit(s);
  return buildScenario(s, source());
}

}  // namespace cotrans
