// One agent of the paper's decentralized scheme (Section 4) at one sampling instant t_j: builds
// its FHOCP's data (eq. mpc_minimazation for the leader, eq. mpc_followers for the followers)
// from the measured team state and the predictions the agent has, solves it and applies the
// first input (eq. optimal_input). The in-process closed loop (`runDecentralized`) and the agent
// process (`cotrans agent`, DDS) both run this class, so both compute the same numbers.
#pragma once

#include <functional>
#include <memory>
#include <vector>

#include <Eigen/Core>

#include "cotrans/agent/agent_controller.hpp"
#include "cotrans/agent/messages.hpp"
#include "cotrans/agent/team_configuration.hpp"
#include "cotrans/agent/team_task.hpp"

namespace cotrans {

/// Agent volumes A_i(q) in world coordinates at joint positions q (forward kinematics into d).
std::vector<WorldEllipsoid<double>> volumesAt(const RobotModel& r, RobotData& d,
                                              const VecJ<double>& q);

/// Agent i's NMPC in the team: priority i (0 = the leader, which plans the object's motion).
class DecentralizedAgent {
 public:
  /// The prediction agent l < i transmitted last, or nullptr when none arrived yet (then its
  /// measured current state stands for every node).
  using PredictionOf = std::function<const Prediction*(int l)>;

  /// `pool`: where its OCP runs its parallel and background work (AgentOcp); it must outlive
  /// the agent.
  /// `task`: the team's task (sim/scenario.hpp: Scenario::teamTask), shared by the agents of a
  /// process and kept alive by each.
  DecentralizedAgent(std::shared_ptr<const TeamTask> task, int id,
                     std::unique_ptr<NlpSolver> solver, WorkerPool& pool = WorkerPool::instance());
  const TeamTask& task() const { return *task_; }

  int id() const { return id_; }
  /// The team configuration the agent works in (TeamConfiguration::initial until reconfigured).
  const TeamConfiguration& configuration() const { return cfg_; }
  bool isLeader() const { return conf_.role == AgentRole::kLeader; }
  /// A leader failover or a rejoin (team_configuration.hpp): from the next step on the agent
  /// solves what `cfg` gives it (configureAgent: role, settings, renormalized share), a new FHOCP
  /// made with `solver` (the previous plan is dropped; the input applied so far is kept for the
  /// rate bound), its model carrying the passive robots measured in x at every step. A leader's
  /// LQR terminal weight is computed again with the new share and the load at x.
  void reconfigure(const TeamConfiguration& cfg, std::unique_ptr<NlpSolver> solver,
                   const Eigen::VectorXd& x);
  /// One sampling instant: x the measured team state (TeamModel layout), `prediction_of` the
  /// higher-priority agents' predictions (by the configuration's priorities; a passive robot's
  /// volumes are taken at its measured state, as a lower-priority agent's). A prediction that
  /// started at an earlier instant s < j is read shifted by j - s nodes (its last node held).
  /// Followers track `leader_plan`'s x_O1, v_O1 read the same way (ignored by the leader). Sets u()
  /// to the input applied next. With `hold_pose` the team holds: the leader steers the object to
  /// rest at that pose (x_des := hold_pose) and a follower tracks it at rest (x_O1 = hold_pose,
  /// v_O1 = 0 at every node) instead of the leader's plan, each with every constraint of its FHOCP.
  AgentStepResult step(int j, double t, const Eigen::VectorXd& x, const PredictionOf& prediction_of,
                       const Prediction* leader_plan, const VecT<double>* hold_pose = nullptr);
  /// The object's pose x_O1 through the leader's kinematics at the measured team state x: the
  /// pose every agent computes alike from the same measurement.
  VecT<double> objectPose(const Eigen::VectorXd& x);
  /// The braking input of the fallback (agent/fallback.hpp) from the measured state x, without
  /// a solve: what the plant applies to the robot of an agent that sent no input. Sets u().
  AgentStepResult brake(const Eigen::VectorXd& x);
  /// The current plan as a message.
  Prediction prediction(int j, double t) { return ctrl_->prediction(j, t); }
  /// The inputs the current plan applies from this instant on (AgentController::plannedInputs),
  /// as applied to the plant: with offset-free control less the disturbance estimate, within
  /// the input box. Sent with every input (AgentStatus::u_plan) for the plant's plan keeper.
  std::vector<VecT<double>> plannedInputs() const;
  /// `instants` sampling instants passed without a step (a stall): the plan ages by as many.
  void elapse(int instants) { ctrl_->elapse(instants); }
  /// The input applied over the current interval (zero before the first step).
  const VecT<double>& u() const { return u_; }
  /// Sets the input applied so far (a process that joins a running team reads it from the
  /// measured state): the input-rate bound and the braking start from it.
  void setInput(const VecT<double>& u);
  /// The inputs every agent applied in the previous interval (u[i] of agent i; the plant's
  /// measured state carries them): a leader's wrench-rate rows of its followers start from
  /// theirs (AgentOcpInput::follower_u_prev). Not set (or cleared by an empty vector): those
  /// rows estimate them. Used by the next step only.
  void setTeamInputs(const std::vector<VecT<double>>& u);
  /// The object goal x_des (dim m) from the next step on: the leader's cost and terminal error
  /// (eq. mpc_minimazation), in every role this agent takes later (a failover keeps it). The
  /// scenario's goal until set; copied into inline storage, no allocation. A leader's LQR
  /// terminal weight stays the one computed at the scenario's goal. Throws
  /// std::invalid_argument on another dimension.
  void setGoal(const VecT<double>& x_des);
  /// The object goal in effect.
  const VecT<double>& goal() const { return goal_; }

 private:
  /// The passive load of the configuration at the measured state x into the OCP's model.
  void updateLoad(const Eigen::VectorXd& x);
  // the steps of step(), in order: each fills its part of the OCP's input
  /// Every robot's measured configuration q_l and volumes at x (q_, volumes_), and the object
  /// pose of this agent's kinematics (p_O_, R_O_).
  void measureTeam(const Eigen::VectorXd& x);
  /// Offset-free control: w^ from the one-step prediction error of the own model.
  void estimateDisturbance(AgentOcpInput& in);
  /// The other agents' volumes at every node: a higher-priority agent's from its transmitted
  /// prediction (read shifted), a lower-priority or passive one's at its current state, carried
  /// with the planned object pose (AgentOcpInput::carried_others) or, with the paper's rule, held.
  void setOthersVolumes(AgentOcpInput& in, int j, const PredictionOf& prediction_of);
  /// Leader: its carried robots' rows (first-order rate maps and joint positions, or the exact
  /// rows' seeds) and their volumes attached to the object.
  void setCarriedRows(AgentOcpInput& in, const Eigen::VectorXd& x);
  /// Follower: the reference, the leader's plan shifted to j or the hold pose at rest.
  void setReference(AgentOcpInput& in, int j, const Prediction* leader_plan,
                    const VecT<double>* hold_pose) const;

  std::shared_ptr<const TeamTask> task_;
  WorkerPool* pool_;
  int id_;
  TeamConfiguration cfg_;
  ConfiguredAgent conf_;
  std::unique_ptr<TeamData> load_data_;  ///< passiveLoad's workspace (made at a failover)
  std::unique_ptr<AgentController> ctrl_;
  std::vector<RobotData> rdata_;  ///< every robot's kinematics workspace
  std::vector<VecJ<double>> q_;   ///< every robot's measured configuration at this step
  std::vector<std::vector<WorldEllipsoid<double>>> volumes_;  ///< and its volumes there
  Eigen::Vector3d p_O_;  ///< the object pose of this agent's kinematics at this step (measureTeam)
  Eigen::Matrix3d R_O_;
  std::vector<std::unique_ptr<CoupledAgentDataTpl<AD>>> pose_ad_;  ///< leader: followers' poses
  VecT<double> u_;
  std::vector<VecT<double>> team_u_;  ///< setTeamInputs: every agent's previous input
  VecT<double> goal_;                 ///< the object goal x_des in effect (setGoal)
  // offset-free control (controller.disturbance_gain > 0, not in the paper; docs/plants.md):
  // the estimate w^ of a constant input disturbance, the state measured last and the model
  // input in effect since (u applied + w^)
  VecT<double> w_hat_, u_model_;
  VecX<double> x_last_;
  bool has_last_ = false;
  Eigen::MatrixXd A_stage_, B_stage_;
};

/// Node k of a prediction made at instant `made` and read at instant j >= made (held at N).
inline std::size_t shiftedNode(int k, int made, int j, std::size_t nodes) {
  const std::size_t s = static_cast<std::size_t>(k + std::max(0, j - made));
  return std::min(s, nodes - 1);
}

}  // namespace cotrans
