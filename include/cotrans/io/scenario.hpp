// A complete scenario: the team (plant), each agent's controller model and OCP settings, start,
// goal, obstacles, timing and solver options.
//
// A scenario has two layers. ScenarioSpec is the plain description, the values of a scenario
// file (docs/scenario-format.md), with every default filled in. buildScenario derives from it
// the models and settings the simulation uses (robots, grasps, start configurations by inverse
// kinematics, per-agent OCP settings with their constraint counts) and checks that the result
// describes a valid transport task. paperScenario() is the shipped scenarios/paper.yaml, built
// into the library.
#pragma once

#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "cotrans/model/mismatch.hpp"
#include "cotrans/model/team.hpp"
#include "cotrans/ocp/agent_ocp.hpp"

namespace cotrans {

/// Invalid scenario description. The message names the source (file), the field path (e.g.
/// `agents[2].load_share`) and what was expected.
class ScenarioError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

enum class RobotType { kPlanarMobileManipulator, kFloatingBaseManipulator };

/// The transported object as described in a scenario file.
struct ObjectSpec {
  std::string name = "object";
  double mass = 0.0;
  /// Box dimensions (object frame); they give the inertia when `inertia` is not given.
  std::optional<Eigen::Vector3d> size;
  Eigen::Matrix3d inertia = Eigen::Matrix3d::Zero();  ///< about the COM, object axes
  Ellipsoid volume;                                   ///< bounding ellipsoid C_O, object frame
  std::vector<TaskComponent> task;                    ///< task rows (same for every agent)
  VecT<double> start, goal;                           ///< x_O at the start and the goal
};

/// One agent as described in a scenario file.
struct AgentSpec {
  std::string name;
  RobotType type = RobotType::kPlanarMobileManipulator;
  PlanarMobileManipulatorParams planar;    ///< used when type is planar
  FloatingBaseManipulatorParams floating;  ///< used when type is floating base
  std::optional<Grasp> grasp;              ///< none: derived from q and object.start
  double load_share = 0.0;                 ///< c_i
  Eigen::VectorXd u_max;                   ///< |u_j| bound per task row (dim m)
  double du_max = std::numeric_limits<double>::infinity();  ///< |du_j/dt| bound
  std::optional<VecJ<double>> q;  ///< start configuration; none: inverse kinematics
};

/// Controller options shared by every agent (AgentOcpSettings fields not derived elsewhere).
struct ControllerSpec {
  int substeps = 1;
  TerminalMode terminal = TerminalMode::kOff;  ///< soft made every leader solve fail (docs)
  double terminal_penalty = 100.0;
  double speed_margin = 0.0;     ///< relative tightening of speed bounds in the OCPs
  double position_margin = 0.0;  ///< joint limits tightened by this in the OCPs (rad, m)
  double det_margin = 0.0;       ///< relative tightening of det_eps in the OCPs
  double brake_gain = 5.0;       ///< fallback braking gain
  /// Recovery solve with soft state constraints before the fallback (AgentOcpSettings::recovery;
  /// not in the paper; opt-in), and its penalty relative to the cost's scale (recovery_penalty).
  bool recovery = false;
  double recovery_penalty = 1e3;
  /// Offset-free control (not in the paper): gain in [0, 1] of each agent's estimate of a
  /// constant input disturbance w_i (the plant acts like its model driven by u_i + w_i); the
  /// agent applies u_i - w_i. 0: off (the paper's scheme). sim/closed_loop.hpp.
  double disturbance_gain = 0.0;
  double track_tolerance = 0.05;  ///< follower: residual above which a leader plan is infeasible
  bool gravity_compensated_cost = true;
  bool lqr_terminal_weight = true;
  bool carry_follower_volumes = true;     ///< leader: num_attached_volumes = followers' volumes
  bool bound_follower_arm_speeds = true;  ///< leader: follower_arm_speed_limits
  bool bound_follower_joints = true;      ///< leader: follower_q_lower/upper
  /// leader: the followers' singularity margins |det(J_l J_l^T)| >= det (needs the exact
  /// follower kinematics)
  bool bound_follower_singularity = false;
  /// leader: the follower rows exact at every node (AgentOcpSettings::follower_models: the
  /// followers' configurations by inverse kinematics at each planned object pose); false: first
  /// order about t_j
  bool exact_follower_kinematics = false;
  /// leader: the followers' input boxes on the wrenches they need along its plan
  /// (AgentOcpSettings::follower_u_max; needs the exact follower kinematics), tightened by
  /// follower_input_margin (relative)
  bool bound_follower_inputs = false;
  double follower_input_margin = 0.05;
};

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

/// The plain description of a scenario: the values of a scenario file.
struct ScenarioSpec {
  std::string name;
  double dt = 0.1;  ///< sampling period h
  int horizon = 5;  ///< N stages (T_p = N h)
  double duration = 60.0;
  double plant_dt = 1e-3;
  Eigen::Vector3d gravity = Eigen::Vector3d(0, 0, -9.81);
  ObjectSpec object;
  std::vector<AgentSpec> agents;
  std::vector<Ellipsoid> obstacles;
  Eigen::VectorXd Q, R, P;       ///< diagonals (dim 2m, m, 2m)
  Eigen::VectorXd track_weight;  ///< followers' tracking weight diagonal (dim 2m)
  double epsilon_terminal = 0.01;
  double det_eps = 1e-3;
  double joint_eps = 0.0;  ///< finite arm joint limits shrink by this much on each side
  double clearance = 0.0;
  ControllerSpec controller;
  NlpSolverSettings solver;
  double converged_position = 1e-2;     ///< m
  double converged_orientation = 1e-2;  ///< rad
  PlantSpec plant;
};

/// The scenario limits on the team size.
inline constexpr int kMinAgents = 2;
inline constexpr int kMaxAgents = 8;
/// Tolerance on the disagreement of the agents' object poses at the start.
inline constexpr double kGraspTolerance = 1e-6;

struct Scenario {
  std::string name = "paper";
  std::string source;                     ///< where it was loaded from (file name)
  ScenarioSpec spec;                      ///< the description it was built from
  TeamModel team;                         ///< the plant's ground truth
  std::vector<CoupledAgentModel> agents;  ///< agent i's own model (robot, object, grasp, c_i)
  std::vector<VecJ<double>> q0;           ///< start configurations
  VecT<double> x_des;                     ///< goal pose of the object
  std::vector<Ellipsoid> obstacles;
  double dt = 0.1;            ///< sampling period h
  double duration = 60.0;     ///< simulated time
  double plant_dt = 1e-3;     ///< plant step: RK4 step, and every constraint checked after it
  AgentOcpSettings leader;    ///< leader OCP (agent 0)
  AgentOcpSettings follower;  ///< follower OCP of agent 1 (kept for compatibility)
  /// OCP settings of every agent (agent 0 the leader); the constraint counts (other agents'
  /// volumes) differ between agents when the robots differ.
  std::vector<AgentOcpSettings> agent_settings;
  NlpSolverSettings solver;
  double converged_position = 1e-2;     ///< m
  double converged_orientation = 1e-2;  ///< rad

  /// OCP settings of agent i: agent_settings[i] when present, else leader or follower.
  const AgentOcpSettings& settingsOf(int i) const;
};

/// Derives the models and settings from a description and validates them; throws ScenarioError
/// naming `source` and the field.
Scenario buildScenario(const ScenarioSpec& spec, const std::string& source);

/// The paper's Section 5 example with our documented choices (docs/model.md): the shipped
/// scenarios/paper.yaml, embedded at build time.
Scenario paperScenario();
/// The text of the embedded scenarios/paper.yaml.
const char* paperScenarioYaml();

}  // namespace cotrans
