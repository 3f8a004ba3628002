// Closed loop: the agents' NMPCs at the sampling period h on the closed-chain plant, which
// integrates with a finer RK4 step. Agents measure their own and the other agents' states from
// the plant (Assumption 2); the object is seen through each agent's own kinematics.
// Inputs are piecewise constant task-space wrenches u_i over each sampling interval; the joint
// torques tau_i = J_i(q_i)^T u_i follow the plant's state at every plant step.
#pragma once

#include <cstdint>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "cotrans/agent/run_stats.hpp"
#include "cotrans/comm/faults.hpp"
#include "cotrans/comm/validation.hpp"
#include "cotrans/sim/constraint_monitor.hpp"
#include "cotrans/sim/plant.hpp"
#include "cotrans/sim/scenario.hpp"
#include "cotrans/solver/nlp.hpp"
#include "cotrans/solver/solver_factory.hpp"

namespace cotrans {

/// One logged plant instant.
struct TrajectorySample {
  double t = 0.0;
  VecT<double> x_O, v_O;  ///< object, through agent 1's kinematics
  std::vector<VecJ<double>> q, qd;
  std::vector<VecT<double>> u;     ///< inputs applied now
  std::vector<VecE<double>> e;     ///< each agent's error [x_Oi - x_des; v_Oi]
  double obstacle_separation = 0;  ///< min sigma over every body (agents and object) and obstacle
  double agent_separation = 0;     ///< min sigma over volumes of different agents
  double singularity_margin = 0;   ///< min_i |det(J_i J_i^T)| - eps
  double arm_speed_margin = 0;     ///< min_i (bound - ||alpha_dot_i||)
  /// min over agents and joints with a bound of tau_bar - |tau| and tau_dot_bar - |tau_dot| at
  /// the applied input (Problem 1's U_i, jointInputs); 1e9 when no joint has the bound
  double torque_margin = 1e9, torque_rate_margin = 1e9;
  double obstacle_function = 0;    ///< the paper's c(x_O) for the first obstacle
  double grasp_inconsistency = 0;  ///< max_i |x_Oi - x_O1|
  /// signed distances in m (ellipsoidDistance; negative: penetration depth), same pairs as
  /// obstacle_separation and agent_separation; 1e9 when there is no pair
  double obstacle_clearance_m = 1e9;
  double agent_clearance_m = 1e9;
  /// the plant's weld violation (Plant::weldViolation; 0 for rigid grasps)
  double weld_position_m = 0.0, weld_angle_rad = 0.0;
};

/// What the transport did over a run: its faults, what the agents fell back to and what the
/// DDS QoS reported (docs/transport.md). All zero for the in-process channel.
struct TransportStats {
  std::string transport = "in-process";  ///< "in-process" or "dds"
  std::string mode;                      ///< dds: "lockstep" (deterministic) or "real-time"
  int domain = -1;                       ///< dds: the DDS domain id
  // injected faults (on the predictions), summed over the agents
  long predictions_sent = 0, dropped = 0, delayed = 0, duplicated = 0, reordered = 0;
  /// in process: the predictions the agents sent (predictions_sent) and their size on a DDS wire
  /// (wireSize, comm/wire_size.hpp), bytes; not counted over DDS
  long prediction_bytes = 0;
  // what the receivers saw and did
  long duplicates_ignored = 0, out_of_order_ignored = 0;
  long stale_predictions = 0;    ///< higher-priority predictions read shifted (older than j)
  long missing_predictions = 0;  ///< too old or absent: the reader held the team
  /// agent-instants on the input of a hold solve (InputSource::kHold): the team held and the
  /// agent steered the object to rest; a hold whose solve was not usable counts as its fallback
  long agent_holds = 0;
  /// sampling instants at which at least one agent was on a hold solve's input, or the plant
  /// stood in for an agent (in process: a stall or a dying agent)
  long team_hold_samples = 0;
  long plant_brakes = 0;  ///< agent-instants the plant braked a robot whose agent sent no input
  /// agent-instants without the agent's input on which the plant applied its kept plan
  long plan_keeper_inputs = 0;
  /// agent-instants without the agent's input, its plan run out, on which the plant stopped the
  /// robot with its own FHOCP (toward rest, every constraint; PlantFallback)
  long plant_stops = 0;
  /// sampling instants at which the plant did not let robots without input follow their kept
  /// plans because the team could not be braked safely from where the plans end (BrakeCheck):
  /// they stopped at once
  long kept_plans_refused = 0;
  /// agent-instants whose input did not reach the plant by its deadline (the stall, a dead or
  /// slow agent; the plan keeper or the brake stood in)
  long input_deadlines_missed = 0;
  long late_inputs = 0;  ///< inputs that arrived after their instant's deadline (not applied)
  /// paced: instants at which the plant published the state more than half a period late (its
  /// own computation overran the period); the schedule slipped by as much
  long plant_overruns = 0;
  long stalled_instants = 0;  ///< agent-instants of the stall fault (StallFault)
  StallFault stall;           ///< the stall fault of the run (agent -1: none)
  double pace = 0.0;          ///< dds paced mode: simulated / wall-clock speed (0: not paced)
  long liveliness_lost = 0;   ///< LIVELINESS_CHANGED events (a writer not alive), plant side
  long deadlines_missed = 0;  ///< REQUESTED_DEADLINE_MISSED events, plant side
  long agent_kills = 0, agent_restarts = 0;  ///< injected by `cotrans run --kill-agent`
  KillFault kill;  ///< in process: the kill fault of the run (agent -1: none)
  // leader failover (docs/transport.md, "Failover"): the team configurations of the run
  long failovers = 0;                    ///< configurations that dropped a dead agent
  std::vector<double> failover_times_s;  ///< the sampling instant each took effect at
  long rejoins = 0;                      ///< configurations that took a restarted agent back
  std::vector<double> rejoin_times_s;
  int epoch = 0;  ///< the configuration epoch at the end of the run (0: never reconfigured)
  /// every configuration of the run: "epoch E: 2>3, passive 1" with the time it took effect
  std::vector<std::pair<double, std::string>> configurations;
  long passive_instants = 0;  ///< robot-instants a passive robot was carried by the live agents
  /// the live agents could not carry the load of a dead agent's robot (canCarry): the team held
  /// from safe_stop_time_s on instead of failing over, for the reason given
  bool safe_stop = false;
  double safe_stop_time_s = -1.0;
  std::string safe_stop_reason;
  std::vector<int> lost_agents;  ///< agents (1-based) missing when the run stopped
  /// received samples dropped as invalid (comm/validation.hpp), per reason, over every process
  RejectCounts rejected{};
  /// the same per process ("plant", "agent_1", ...): the total it dropped
  std::map<std::string, long> rejected_by;
  std::uint64_t scenario_digest = 0;  ///< dds: the team's scenario digest (0: none)
  /// dds: the goals that reached the plant on rt/cotrans/goal (docs/transport.md, "ROS 2 out of
  /// the box"): every sample received, those applied, the refused ones by reason (checkGoal's
  /// GoalFault, or the wire's RejectReason), and the goal in effect at the end
  long goals_received = 0, goals_applied = 0;
  std::map<std::string, long> goals_rejected;
  std::int64_t goal_id = 0;   ///< the id of the goal in effect at the end (0: the scenario's)
  std::vector<double> goal;   ///< its x_des (dds; empty in process)
  double goal_time_s = -1.0;  ///< the sampling instant the last applied goal took effect at
};

/// One agent's plan at one sampling instant (plans.csv, docs/outputs.md): its predicted joint
/// positions at the horizon's nodes k = 0..N, as it transmitted them (decentralized) or as the
/// centralized OCP planned them.
struct PlanRecord {
  int agent = 0;                ///< 0-based (0: the scenario's leader)
  double t = 0.0;               ///< the sampling instant t_j the plan starts at
  std::vector<VecJ<double>> q;  ///< q^_k, k = 0..N
};

struct RunResult {
  std::string controller = "decentralized";
  std::string solver = "ipopt";
  std::string plant = "rk4";  ///< Plant::name() of the plant the run was on
  int steps = 0;
  double sim_time_s = 0.0;
  double wall_time_s = 0.0;
  std::vector<TrajectorySample> samples;  ///< t = 0, then every `log_period` (whole plant steps)
  std::vector<AgentRunStats> agents;
  // extrema over every plant step
  double min_obstacle_separation = 1e9, min_agent_separation = 1e9, min_singularity_margin = 1e9;
  double min_arm_speed_margin = 1e9, max_abs_input = 0.0, max_obstacle_function = -1e9;
  double min_torque_margin = 1e9, min_torque_rate_margin = 1e9;  ///< 1e9: no such bound
  double max_grasp_inconsistency = 0.0;
  /// the plant's weld violation over every plant step (has_welds: the plant has soft grasps)
  bool has_welds = false;
  double max_weld_position_m = 0.0, max_weld_angle_rad = 0.0;
  /// signed distances in metres (exact, ellipsoid to ellipsoid; negative: penetration depth)
  double min_obstacle_clearance_m = 1e9, min_inter_agent_clearance_m = 1e9;
  double time_to_converge_s = -1.0;  ///< first time after which the goal is held (-1: never)
  /// The paper's stage cost summed along the closed loop at the sampling instants t_j:
  /// sum_j h e_1(t_j)^T Q e_1(t_j) (measured object error, the leader's Q) and
  /// sum_j h sum_i u_i,j^T R_i u_i,j (applied inputs): what solvers are compared on.
  double closed_loop_tracking_cost = 0.0, closed_loop_input_cost = 0.0;
  bool converged = false;
  /// every hard constraint at every plant step (and every applied input), against its true
  /// bound; constraints.allHeld() is the run's promise
  ConstraintReport constraints;
  bool plant_failed = false;
  std::string plant_error;
  /// ClosedLoopOptions::stop ended the run early: steps and sim_time_s say how far it got, and
  /// it did not converge
  bool interrupted = false;
  std::string interrupted_by;  ///< what stopped it (set by the caller, e.g. "SIGINT")
  TransportStats transport;
  /// every agent's plan at every sampling instant (in-process runs; empty over DDS)
  std::vector<PlanRecord> plans;
};

/// What ClosedLoopOptions::on_progress is told after every sampling instant: how far the run
/// got and the object's error to its goal at the plant state reached (the true state, not the
/// measured one; through agent 1's kinematics, the rows of TrajectorySample::e[0]).
struct RunProgress {
  int step = 0;                        ///< sampling instants done
  int steps = 0;                       ///< the run's sampling instants
  double t = 0.0;                      ///< simulated time reached, s
  double duration = 0.0;               ///< the run's simulated duration, s
  double fraction = 0.0;               ///< step / steps, in [0, 1]
  double position_error_m = 0.0;       ///< norm of the position rows of x_O - x_des
  double orientation_error_rad = 0.0;  ///< norm of its orientation rows (0 without any)
};

struct ClosedLoopOptions {
  /// Time between logged samples (trajectory.csv), rounded to a whole number of plant steps, at
  /// least one; every constraint is checked at every plant step either way.
  double log_period = 0.01;
  std::function<void(double progress)> progress;  ///< called after every sampling instant
  /// Called after every sampling instant (after `progress`) with the time reached and the
  /// object's error there; computed only when set, on a workspace of its own: the run's results
  /// do not depend on it.
  std::function<void(const RunProgress&)> on_progress;
  /// Told of the run's events as one line each ("t = 8.00 s: team configuration ..." at a
  /// failover, a safe stop); none: the library prints nothing. The CLI writes them to stderr.
  std::function<void(const std::string& line)> on_event;
  std::string solver = "ipopt";  ///< one of availableSolvers()
  /// The threads the run uses: the agents' stage linearizations and prefetch, and the plant
  /// loop's measurement of each interval. None: the shared WorkerPool::instance(). A pool of
  /// your own (WorkerPool(0): everything on the calling thread) starts no other thread; it must
  /// outlive the run. The results do not depend on it.
  WorkerPool* pool = nullptr;
  /// Overrides `solver`: makes the solver of agent i (0 for the centralized controller).
  std::function<std::unique_ptr<NlpSolver>(int agent)> make_solver;
  /// The plant to run on (default: makeRk4Plant). The controllers see its state with the
  /// scenario's measurement noise (plant.noise, seeded by plant.seed) at each sampling instant.
  std::function<std::unique_ptr<Plant>(const Scenario&)> make_plant;
  /// Asked before every sampling instant: true stops the run there (RunResult::interrupted),
  /// e.g. on SIGINT. Must be cheap.
  std::function<bool()> stop;
  /// The stall fault (decentralized controller only): the stalled agent's inputs do not reach
  /// the plant, which applies its kept plan, then brakes; its predictions age (read shifted,
  /// then the team holds, as over DDS: docs/transport.md). factor > 1 needs a paced DDS run.
  StallFault stall;
  /// The kill fault (decentralized controller only): the killed agent's robot is run by the
  /// plant's fallback for the instant of its death, then the next agent by priority takes the
  /// leader's FHOCP over (or, when the rest cannot carry the load, the team comes to a safe stop);
  /// a restart rejoins as the lowest-priority follower (docs/transport.md, "Failover").
  KillFault kill;
  /// Failover: the live agents must hold the load at rest within (1 - carry_margin) u_max
  /// (canCarry, team_configuration.hpp), else the safe stop.
  double carry_margin = 0.2;
  /// A higher-priority prediction at most this many instants old is read shifted; older, the
  /// reader holds the team (DdsTeamOptions::max_prediction_age).
  int max_prediction_age = 3;
  /// Measure the cost unit of every agent (AgentRunStats::model_evaluation_s; sim/cost_unit.hpp)
  /// when the loop starts, before its wall clock starts: a few ms per agent.
  bool measure_cost_unit = true;
};

/// Every hard state constraint at the team state x against its true bound, as a run checks each
/// plant state (clearances, joint positions and speeds, arm speeds, singularity margins, the
/// object's pitch; not the inputs): each breach added to `report` at time t. td: a workspace of
/// the scenario's team.
void checkHardConstraints(const Scenario& scenario, TeamData& td, const Eigen::VectorXd& x,
                          double t, ConstraintReport& report);

/// The cost unit of every agent's solves (sim/cost_unit.hpp) into res.agents[i].model_evaluation_s:
/// one entry per agent, or (the centralized controller's one entry) the mean over the team's
/// robots. The closed loop calls it before its wall clock starts (measure_cost_unit); the DDS
/// plant after its agents have exited, so that their start-up does not share the cores with it.
void assignCostUnit(const Scenario& scenario, RunResult& res);

/// Our closed-chain plant for the scenario: Rk4TeamPlant on the team with the scenario's
/// mismatch and joint damping. Throws std::invalid_argument when the plant section asks for
/// what it cannot model (joint friction, or type mujoco: see sim/mujoco_plant.hpp).
std::unique_ptr<Plant> makeRk4Plant(const Scenario& scenario);

enum class ControllerKind { kDecentralized, kCentralized };

/// Runs the paper's decentralized leader-follower scheme (Section 4) on the scenario.
RunResult runDecentralized(const Scenario& scenario, const ClosedLoopOptions& options = {});
/// Runs the centralized NMPC baseline: one FHOCP over every agent's states and inputs.
RunResult runCentralized(const Scenario& scenario, const ClosedLoopOptions& options = {});
/// Dispatches on the controller kind.
RunResult runClosedLoop(const Scenario& scenario, ControllerKind kind,
                        const ClosedLoopOptions& options = {});
/// Computes the inputs u_i of every agent at sampling instant j from the plant state x.
using SampleController = std::function<void(int j, double t, const Eigen::VectorXd& x,
                                            std::vector<VecT<double>>& u, RunResult& res)>;
/// The plant loop every controller runs on (the in-process ones and the DDS plant process): at
/// each sampling instant `controller` sets the inputs from the measured state, then the plant
/// integrates at its finer step and every constraint margin is recorded at every plant step.
/// `init` carries the controller's fields (name, solver, agents' roles).
/// `passive` (optional, one flag per agent, written by the controller): at each sampling instant
/// after the controller, the plant switches a flagged robot to its passive torque
/// (Plant::setPassive); the input-rate check skips an interval in which a robot is passive or
/// was at the previous one (no agent commands it: docs/transport.md, "Failover").
RunResult simulateClosedLoop(const Scenario& scenario, const ClosedLoopOptions& options,
                             const SampleController& controller, RunResult init,
                             const std::vector<char>* passive = nullptr);

/// What drives a ClosedLoop: the team's inputs at each sampling instant. The paper's scheme in
/// process (DecentralizedTeamController), the centralized baseline (CentralizedTeamController,
/// both in sim/team_controllers.hpp), the DDS plant side (runDdsPlant: the agents' inputs off
/// the wire) and a user's function (FunctionTeamController) are each one. A controller keeps
/// its own state between instants; ClosedLoop owns time, the plant and the margin monitor.
class TeamController {
 public:
  virtual ~TeamController() = default;
  /// The fields a run's result starts with: the controller's name, the solver, the agents'
  /// roles, the transport's settings.
  virtual RunResult initialResult() const = 0;
  /// The inputs u_i of every agent at sampling instant j (time t) from the measured team state
  /// x. On entry u holds the inputs applied over the last interval. Solve records and transport
  /// counts go into res.
  virtual void computeInputs(int j, double t, const Eigen::VectorXd& x,
                             std::vector<VecT<double>>& u, RunResult& res) = 0;
  /// One flag per agent, read after computeInputs: the plant switches a flagged robot to its
  /// passive torque (Plant::setPassive), and the input-rate check skips an interval in which a
  /// robot is passive or was at the previous one (docs/transport.md, "Failover"). nullptr: no
  /// robot is ever passive.
  virtual const std::vector<char>* passive() const { return nullptr; }
  /// The object goal in effect from this sampling instant on, read after computeInputs: the
  /// error e, the convergence and the closed-loop cost are measured against it from this
  /// interval on (a goal sent while the team runs: docs/transport.md, "ROS 2 out of the box").
  /// nullptr: the goal stays as it was (the scenario's x_des at the start).
  virtual const VecT<double>* goal() const { return nullptr; }
};

/// A TeamController made of a function: `controller` sets the inputs, `init` is the result's
/// start, `passive` (optional, owned by the caller) the flags of TeamController::passive.
class FunctionTeamController final : public TeamController {
 public:
  explicit FunctionTeamController(SampleController controller, RunResult init = {},
                                  const std::vector<char>* passive = nullptr)
      : controller_(std::move(controller)), init_(std::move(init)), passive_(passive) {}
  RunResult initialResult() const override { return init_; }
  void computeInputs(int j, double t, const Eigen::VectorXd& x, std::vector<VecT<double>>& u,
                     RunResult& res) override {
    controller_(j, t, x, u, res);
  }
  const std::vector<char>* passive() const override { return passive_; }

 private:
  SampleController controller_;
  RunResult init_;
  const std::vector<char>* passive_ = nullptr;
};

/// The plant loop run to its end under `controller`, from controller.initialResult().
RunResult simulateClosedLoop(const Scenario& scenario, const ClosedLoopOptions& options,
                             TeamController& controller);

/// The plant loop as an object a user steps from their own clock (simulateClosedLoop runs one
/// to its end): the plant (ClosedLoopOptions::make_plant, default makeRk4Plant), the measured
/// state with the scenario's noise, and the margin monitor that checks every hard constraint at
/// every plant step against its true bound. Each step() is one sampling period h: the
/// controller's inputs from the measured state at t_j, then the plant over [t_j, t_j + h]. The
/// margins of an interval are measured on a worker while the caller goes on; result() waits for
/// them. The scenario must outlive the loop. Example: examples/step_by_step.cpp.
class ClosedLoop {
 public:
  /// At t = 0: the plant at the scenario's start, `init`'s fields (controller, solver, agents)
  /// kept in the result.
  explicit ClosedLoop(const Scenario& scenario, const ClosedLoopOptions& options = {},
                      RunResult init = {});
  ~ClosedLoop();
  ClosedLoop(ClosedLoop&&) noexcept;
  ClosedLoop& operator=(ClosedLoop&&) noexcept;

  /// Back to t = 0 with a new plant and an empty result (but `init`'s fields).
  void reset(RunResult init = {});
  /// One sampling period. `passive`: as simulateClosedLoop's, read after the controller. Returns
  /// false, doing nothing, when the run is over: the scenario's duration reached, the plant
  /// failed (RunResult::plant_failed) or ClosedLoopOptions::stop asked to stop.
  bool step(const SampleController& controller, const std::vector<char>* passive = nullptr);
  /// One sampling period under `controller` (its passive() flags read after its inputs).
  bool step(TeamController& controller);
  /// No step left (the duration reached or the plant failed; a stop is seen by step()).
  bool done() const;
  /// j of the next sampling instant.
  int sample() const;
  /// The simulated time of the plant's state.
  double time() const;
  /// The plant's true state (TeamModel layout); the controllers see it with the noise.
  const Eigen::VectorXd& state() const;
  /// The run so far: every interval stepped is measured (its margins, its constraint checks),
  /// and converged says whether the object is at its goal and has stayed there since.
  const RunResult& result();
  /// Steps to the end and returns the result.
  RunResult run(const SampleController& controller, const std::vector<char>* passive = nullptr);
  /// Steps to the end under `controller` and returns the result.
  RunResult run(TeamController& controller);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};
}  // namespace cotrans
