// The transport task (the paper's Problem 1 without its controllers): the team of mobile
// manipulators that grasp one object, the object, the obstacles, the start and the goal, the
// cost weights and the constraints' epsilons, the sampling period and the horizon.
//
// ProblemSpec is the plain description (the problem's fields of a scenario file,
// docs/scenario-format.md, with every default filled in). buildTransportProblem validates it
// once and builds the immutable TransportProblem in named steps: range checks
// (checkProblemRanges), the object, the team (robots, grasps, start configurations by inverse
// kinematics), and the start (grasps agree, the goal reachable, no singularity, no collision).
// The controllers' settings derived from a problem are in agent/controller_settings.hpp; the
// run (plant, duration, solver) in sim/scenario.hpp.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "cotrans/model/team.hpp"
#include "cotrans/problem/limits.hpp"
#include "cotrans/problem/spec_checker.hpp"

namespace cotrans {

/// How a scenario describes a robot: one of the two parametric presets, or a serial chain given
/// in full as data (docs/scenario-format.md, "Robots").
enum class RobotType { kPlanarMobileManipulator, kFloatingBaseManipulator, kChain };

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
  /// Used when type is chain: the robot as data (joints, links, ee, task, arm joints, gains).
  /// Its name and gravity are set when the problem is built (the agent's name, the problem's
  /// gravity), an empty task is the object's, and the finite limits of its arm joints shrink
  /// by epsilons.joint as the presets' do.
  RobotModel chain;
  std::optional<Grasp> grasp;  ///< none: derived from q and object.start
  double load_share = 0.0;     ///< c_i
  Eigen::VectorXd u_max;       ///< |u_j| bound per task row (dim m)
  double du_max = std::numeric_limits<double>::infinity();  ///< |du_j/dt| bound
  /// Problem 1's joint input bounds |tau_k| <= tau_max(k), |tau_dot_k| <= dtau_max(k) (one
  /// entry per joint, or one for every joint; infinite entries: no bound). Empty: the robot's
  /// own (Joint::effort_limit, effort_rate_limit: a URDF's effort, a chain's fields). Given,
  /// they replace the robot's.
  Eigen::VectorXd tau_max, dtau_max;
  std::optional<VecJ<double>> q;  ///< start configuration; none: inverse kinematics
};

/// The plain description of a transport problem.
struct ProblemSpec {
  std::string name;
  double dt = 0.1;  ///< sampling period h
  int horizon = 5;  ///< N stages (T_p = N h)
  Eigen::Vector3d gravity = Eigen::Vector3d(0, 0, -9.81);
  /// Density rho of the fluid the team moves in (kg/m^3; 0: none), the robots'
  /// RobotModel::fluid_density: with their links' buoyancy volumes, the buoyancy of eq.
  /// (buoyancy) in docs/model.md. The object feels none (it is not part of the paper's model).
  double fluid_density = 0.0;
  ObjectSpec object;
  std::vector<AgentSpec> agents;
  std::vector<Ellipsoid> obstacles;
  Eigen::VectorXd Q, R, P;       ///< diagonals (dim 2m, m, 2m)
  Eigen::VectorXd track_weight;  ///< followers' tracking weight diagonal (dim 2m)
  double epsilon_terminal = 0.01;
  double det_eps = 1e-3;
  double joint_eps = 0.0;  ///< finite arm joint limits shrink by this much on each side
  double clearance = 0.0;
  double converged_position = 1e-2;     ///< m
  double converged_orientation = 1e-2;  ///< rad
};

/// A validated transport problem. Immutable: built once by buildTransportProblem; a variant is
/// built from an edited spec().
class TransportProblem {
 public:
  const ProblemSpec& spec() const { return spec_; }
  /// where it was loaded from (a file name), for messages
  const std::string& source() const { return source_; }
  const std::string& name() const { return spec_.name; }
  /// the robots, grasps and object: the plant's ground truth
  const TeamModel& team() const { return team_; }
  /// agent i's own model (robot, object, grasp, c_i)
  const std::vector<CoupledAgentModel>& agents() const { return agents_; }
  int numAgents() const { return static_cast<int>(agents_.size()); }
  /// start configurations
  const std::vector<VecJ<double>>& q0() const { return q0_; }
  /// goal pose of the object
  const VecT<double>& x_des() const { return spec_.object.goal; }
  const std::vector<Ellipsoid>& obstacles() const { return spec_.obstacles; }
  double dt() const { return spec_.dt; }
  int horizon() const { return spec_.horizon; }

 private:
  TransportProblem() = default;
  friend TransportProblem buildTransportProblem(const ProblemSpec&, const std::string&);
  friend class Scenario;
  friend struct ScenarioTestAccess;  // tests/scenario_access.hpp
  ProblemSpec spec_;
  std::string source_;
  TeamModel team_;
  std::vector<CoupledAgentModel> agents_;
  std::vector<VecJ<double>> q0_;
};

/// Validates `spec` and builds the problem; throws ScenarioError naming `source` and the field.
TransportProblem buildTransportProblem(const ProblemSpec& spec, const std::string& source);

/// The range check of every field of the problem and the limit of every count
/// (docs/scenario-format.md, "Limits and ranges"), the first step of buildTransportProblem.
void checkProblemRanges(const SpecChecker& ck, const ProblemSpec& spec);

/// "agents[i]", the field path of agent i.
std::string agentPath(std::size_t i);

/// The robot of agent `a` as a chain description (RobotType::kChain): a preset's is the
/// RobotModel its factory builds (makePlanarMobileManipulator, makeFloatingBaseManipulator)
/// from the unshrunk parameters, so building either description gives the same robot.
RobotModel robotChainOf(const AgentSpec& a);

/// `spec` with every preset robot written as its chain (robotChainOf); chains stay as they are.
void expandRobotPresets(ProblemSpec& spec);

/// The goal configuration of agent i: inverse kinematics of the goal pose x_des seeded at its
/// start configuration. Throws std::runtime_error when the inverse kinematics does not converge.
VecJ<double> goalConfiguration(const TransportProblem& problem, int i);

/// Why an object goal is refused (checkGoal).
enum class GoalFault { kSize, kNonFinite, kRange, kPitch, kObstacle, kUnreachable };
/// "size", "non_finite", "range", "pitch", "obstacle", "unreachable"
const char* toString(GoalFault f);

struct GoalRefusal {
  GoalFault fault = GoalFault::kSize;
  std::string detail;  ///< what is wrong, with the values
};

/// Whether agent `a`, starting at q0, reaches the object goal pose x_des inside its joint
/// limits (inverse kinematics seeded at q0); `ap` names it ("agents[1]"). The check
/// buildTransportProblem applies to object.goal.
std::optional<GoalRefusal> goalReachable(const CoupledAgentModel& a, const VecJ<double>& q0,
                                         const VecT<double>& x_des, const std::string& ap);

/// The checks of a new object goal x_des for a built problem (a goal sent while the team runs,
/// docs/transport.md, "ROS 2 out of the box"): the task dimension m and finite values, each in
/// object.goal's range (|x| <= kMaxPosition), the pose's hard constraints (an Euler pitch row
/// inside (-pi/2, pi/2); the object's volume at the goal clear of every obstacle by more than
/// epsilons.clearance), and every agent reaching it inside its joint limits (goalReachable, as
/// the scenario's own goal). nullopt: valid.
std::optional<GoalRefusal> checkGoal(const TransportProblem& problem,
                                     const std::vector<double>& x_des);

/// Number of bounding volumes on a robot's links (the order of agentVolumes).
int countVolumes(const RobotModel& r);

}  // namespace cotrans
