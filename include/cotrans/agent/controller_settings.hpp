// The controllers' settings of a scenario: the options every agent's controller shares
// (ControllerSpec, the `controller:` section of a scenario file) and the derivation of each
// agent's OCP settings from a transport problem (deriveAgentSettings): its role, the problem's
// weights, bounds and epsilons, and the constraint counts the team gives it.
#pragma once

#include <vector>

#include "cotrans/ocp/agent_ocp.hpp"
#include "cotrans/problem/transport_problem.hpp"

namespace cotrans {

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
  bool carry_follower_volumes = true;  ///< leader: num_attached_volumes = followers' volumes
  /// every agent: the lower-priority and passive agents' volumes carried with its planned object
  /// pose over the horizon (AgentOcpInput::carried_others); false: held where they are at t_j
  /// (the paper's eq. mpc_constrained_set_1 followers)
  bool carry_lower_priority_volumes = true;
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
  /// leader, with bound_follower_inputs: also the followers' input-rate bounds on the change of
  /// those wrenches over each stage (AgentOcpSettings::follower_du_max), same margin. Opt-in:
  /// over the 30 generated scenarios it fixed one breach and caused others
  /// (docs/generated-scenarios.md)
  bool bound_follower_input_rates = false;
  /// leader, with bound_follower_inputs: those rows (and the rate rows) soft in every solve, an
  /// exact L1 penalty (AgentOcpSettings::soft_follower_inputs): the leader still plans when a
  /// follower has fallen behind, instead of failing and braking. Opt-in
  /// (docs/generated-scenarios.md)
  bool soft_follower_inputs = false;
  /// their L1 penalty relative to the cost's scale (AgentOcpSettings::follower_input_penalty)
  double follower_input_penalty = 100.0;
};

/// The range and logical checks of the controller options (field paths `controller.*`).
void checkControllerSpec(const SpecChecker& ck, const ControllerSpec& c);

/// The controller options that depend on the team (field paths `controller.*`): the exact
/// follower rows need every agent (any of them may be carried, after a failover too) to have as
/// many joints as the task has coordinates, n_i = m: the rows take a follower's configuration at
/// a planned object pose from one inverse-kinematics solution (seeded by its measured
/// configuration), and a redundant follower's own controller may take any other of the family
/// that reaches the pose, so the rows would bound a configuration it does not take;
/// bound_follower_singularity and bound_follower_inputs need the exact rows.
void checkControllerForTeam(const SpecChecker& ck, const TransportProblem& problem,
                            const ControllerSpec& c);

/// The leader's rows of one robot it carries with the object (a follower, or a dead agent's
/// passive robot), as `c` asks: its volumes attached to the object (carry_follower_volumes), its
/// joint limits (bound_follower_joints) and its arm-speed bound (bound_follower_arm_speeds).
void addCarriedRobot(AgentOcpSettings& leader, const RobotModel& carried, const ControllerSpec& c);

/// The OCP settings of every agent (agent 0 the leader) of the scenario's team: the problem's
/// weights, bounds and epsilons, the options `c`, and the constraint counts (obstacles, the
/// other agents' volumes; the leader's rows of the followers it carries).
std::vector<AgentOcpSettings> deriveAgentSettings(const TransportProblem& problem,
                                                  const ControllerSpec& c);

}  // namespace cotrans
