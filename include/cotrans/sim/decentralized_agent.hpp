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
#include "cotrans/agent/plan_keeper.hpp"
#include "cotrans/sim/closed_loop.hpp"
#include "cotrans/sim/plant.hpp"
#include "cotrans/sim/scenario.hpp"
#include "cotrans/sim/team_configuration.hpp"

namespace cotrans {

/// Agent volumes A_i(q) in world coordinates at joint positions q (forward kinematics into d).
std::vector<WorldEllipsoid<double>> volumesAt(const RobotModel& r, RobotData& d,
                                              const VecJ<double>& q);

/// The goal configuration of agent i: inverse kinematics of x_des seeded at its start. Throws
/// std::runtime_error when the inverse kinematics does not converge.
VecJ<double> goalConfiguration(const Scenario& sc, int i);

/// Agent i's NMPC in the team: priority i (0 = the leader, which plans the object's motion).
class DecentralizedAgent {
 public:
  /// The prediction agent l < i transmitted last, or nullptr when none arrived yet (then its
  /// measured current state stands for every node).
  using PredictionOf = std::function<const Prediction*(int l)>;

  /// `pool`: where its OCP runs its parallel and background work (AgentOcp); it must outlive
  /// the agent.
  DecentralizedAgent(const Scenario& sc, int id, std::unique_ptr<NlpSolver> solver,
                     WorkerPool& pool = WorkerPool::instance());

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

 private:
  /// The passive load of the configuration at the measured state x into the OCP's model.
  void updateLoad(const Eigen::VectorXd& x);

  const Scenario& sc_;
  WorkerPool* pool_;
  int id_;
  TeamConfiguration cfg_;
  ConfiguredAgent conf_;
  std::unique_ptr<TeamData> load_data_;  ///< passiveLoad's workspace (made at a failover)
  std::unique_ptr<AgentController> ctrl_;
  std::vector<RobotData> rdata_;  ///< every robot's kinematics workspace
  std::vector<std::unique_ptr<CoupledAgentDataTpl<AD>>> pose_ad_;  ///< leader: followers' poses
  VecT<double> u_;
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

/// What the plant applies to agent i's robot at an instant without the agent's input (late,
/// stalled or dead; docs/transport.md, "The plan keeper"): the agent's last received plan
/// shifted by the instants elapsed while it lasts (kept within the input and rate bounds around
/// the input applied last, which matters only when a newer plan replaced the one followed); then
/// the robot's own stop: its FHOCP solved toward rest at the measured object pose (the hold, with
/// the obstacles, the other agents' measured volumes and every bound of the agent's problem), by
/// one real-time iteration per instant (sqp-rti, whatever the agents' solver: bounded cost); and
/// only when that solve is not usable, the brake (agent/fallback.hpp), from the measured state and
/// the input applied last.
class PlantFallback {
 public:
  enum class Kind { kPlanKeeper, kStop, kBrake };
  /// `pool`: that of the robot's own stop solve (a DecentralizedAgent)
  PlantFallback(const Scenario& sc, int id, WorkerPool& pool = WorkerPool::instance());
  /// A received plan (AgentStatus::u_plan, made at instant `sample`); older ones are ignored,
  /// and so is a plan made before the instant the plant last stopped the robot: it was solved
  /// for a team that had not stopped.
  void keep(int sample, std::vector<VecT<double>> inputs) {
    if (sample < stopped_at_) return;
    keeper_.keep(sample, std::move(inputs));
  }
  const PlanKeeper& keeper() const { return keeper_; }
  /// Whether the kept plan has an input for instant j.
  bool hasPlan(int j) const { return keeper_.inputAt(j) != nullptr; }
  /// The input for instant j: u holds the input applied last and receives the one to apply.
  /// With `allow_plan` false the robot stops (its stop, else the brake) even while its kept
  /// plan lasts, and the plan is dropped (applyPlantFallbacks).
  Kind apply(int j, const Eigen::VectorXd& x, VecT<double>& u, bool allow_plan = true);
  /// Input j of the kept plan (hasPlan(j) must hold) within the input set U_i around u, the
  /// input applied last (withinInputSet); u receives it.
  void followPlan(int j, VecT<double>& u) const;

 private:
  const Scenario& sc_;
  WorkerPool* pool_;
  int id_;
  PlanKeeper keeper_;
  std::unique_ptr<DecentralizedAgent> stop_;  ///< the robot's own NMPC, made at the first stop
  int last_stop_ = -1;                        ///< the instant it solved last
  int stopped_at_ = -1;  ///< the first instant of the plant's latest stop of the robot
};

/// The wrench equivalent of passive robot i's torque at the team state x: its task-space gravity
/// g_i (d: robot i's workspace). Logged as the input of a passive robot, and the input applied so
/// far when its agent rejoins (docs/controllers.md, "Leader failover").
VecT<double> passiveWrench(const Scenario& sc, RobotData& d, int i, const Eigen::VectorXd& x);

/// The plant's test before robots without their agent's input follow their kept plans
/// (docs/transport.md, "The plan keeper"): on the controllers' model (RK4 at the plant step, no
/// mismatch), from the team state x, every robot follows its newest kept plan (the robots whose
/// inputs arrived too, with the plans they sent) until the first of them runs out, and then every
/// robot brakes (u = u_g - brake_gain v_O within its input and rate bounds, agent/fallback.hpp)
/// until the team is at rest (every joint speed below kRest) or kMaxBrake seconds passed. The plans
/// pass when every hard constraint holds at every predicted plant state against its true bound
/// (checkHardConstraints) and the team came to rest. A plan is safe for as long as it lasts, but
/// not necessarily afterwards: a plan made for a team in motion may end where nothing can stop
/// it short of an obstacle, and the stop then starts too late. So a plan that fails this test is
/// not followed: the robots without input stop at once, while their stop can still succeed.
class BrakeCheck {
 public:
  static constexpr double kRest = 0.02;     ///< rad/s (or m/s): at rest below it
  static constexpr double kMaxBrake = 4.0;  ///< s: the longest predicted brake
  explicit BrakeCheck(const Scenario& sc);
  /// u: the inputs applied over the last interval (the rate bounds start from them); passive:
  /// one flag per robot (empty: none passive), a passive robot takes its passive torque;
  /// max_plan: the plans are followed for at most that many instants (0: every robot brakes at
  /// once).
  bool plansThenBrakeHold(int j, const Eigen::VectorXd& x, const std::vector<VecT<double>>& u,
                          const std::vector<PlantFallback>& plant_side,
                          const std::vector<char>& passive = {}, int max_plan = 1 << 30);
  /// The last test: the first breach predicted (empty when none), and the predicted instants on
  /// plans and braking.
  const ConstraintReport& lastReport() const { return report_; }
  int planInstants() const { return plan_instants_; }
  double brakeSeconds() const { return brake_s_; }

 private:
  const Scenario& sc_;
  Rk4TeamPlant plant_;
  TeamData td_;
  std::vector<CoupledAgentData> cd_;
  ConstraintReport report_;
  int plan_instants_ = 0;
  double brake_s_ = 0.0;
};

/// What the plant applies at instant j to the robots without their agent's input, decided for
/// the team rather than robot by robot (docs/transport.md, "The plan keeper"). A rigidly
/// coupled team cannot have one robot follow its kept plan while another stops: each planned
/// input assumed the other robots' planned inputs. So the kept plans are applied only while
/// every robot without input still has one; as soon as one of them has none, all of them stop
/// (each its own stop, else the brake) and their kept plans are dropped. missing[i] != 0 marks
/// robot i; kinds[i] receives what was applied to it (left as it was for the others).
/// With `check`, the kept plans must also pass check->plansThenBrakeHold (above; `passive` as
/// there), else the robots without input stop at once, unless braking at once is predicted to
/// breach a constraint sooner than the plans (then the plans are followed and the test is made
/// again at the next instant). Returns whether the check refused the kept plans.
bool applyPlantFallbacks(int j, const Eigen::VectorXd& x, const std::vector<char>& missing,
                         std::vector<PlantFallback>& plant_side, std::vector<VecT<double>>& u,
                         std::vector<PlantFallback::Kind>& kinds, BrakeCheck* check = nullptr,
                         const std::vector<char>& passive = {});

/// "plan-keeper", "plant-stop" or "plant-brake" (solves.csv's fallback column).
const char* toString(PlantFallback::Kind k);
/// The source of an input the plant applied (solves.csv's fallback column): kPlanKeeper,
/// kPlantStop or kPlantBrake.
InputSource inputSourceOf(PlantFallback::Kind kind);
/// Counts an instant the plant applied `kind` to a robot in the transport's statistics
/// (plan_keeper_inputs, plant_stops or plant_brakes).
void countPlantInput(PlantFallback::Kind kind, TransportStats& ts);

}  // namespace cotrans
