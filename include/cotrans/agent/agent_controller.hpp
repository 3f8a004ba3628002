// One agent's NMPC: its OCP, its solver, the warm start and the safe fallback.
#pragma once

#include <memory>
#include <vector>

#include "cotrans/agent/fallback.hpp"
#include "cotrans/agent/messages.hpp"
#include "cotrans/agent/receding_plan.hpp"
#include "cotrans/ocp/agent_ocp.hpp"

namespace cotrans {

struct AgentStepResult {
  VecT<double> u;  ///< input applied over the next interval
  /// The solver's report of the (hard) solve; after a recovery solve, with its time and
  /// iterations added (solve_time_s, iterations, qp_iterations: the agent's whole computation).
  NlpSolveResult solve;
  /// The hard solve was not usable and the recovery solve ran (AgentOcpSettings::recovery):
  /// its report. Its point was applied (fallback_kind kRecovery) when recoveredSolve(recovery).
  bool recovery_tried = false;
  NlpSolveResult recovery;
  bool fallback = false;  ///< the solve failed and the fallback input is applied
  FallbackKind fallback_kind = FallbackKind::kNone;
  double tracking_residual = 0;  ///< follower: max |x_Oi - x_O1| + |v_Oi - v_O1| over the plan
  /// Follower: its solution keeps every own constraint but misses the leader's object
  /// trajectory by more than track_tolerance: the leader's plan is infeasible for it. It then
  /// applies that constrained least-squares plan (the closest it can safely get) and reports it.
  bool leader_plan_infeasible = false;
  /// The preparation done ahead in the background for this solve (AgentOcp::prefetchDynamics
  /// after the previous one): its CPU seconds, wherever they ran, and the stages it supplied.
  double prefetch_time_s = 0;
  int prefetched_stages = 0;
};

/// Sampled-data receding horizon control of one agent (eq. optimal_input): at each sampling
/// instant solve the OCP from the measured state, apply the first input, transmit the plan.
/// Fallback when a solve fails (status not solved/acceptable/max-iterations, or a point that
/// violates the constraints by more than 1e-6): the recovery solve with soft state constraints
/// (AgentOcpSettings::recovery), then the previous plan shifted while it lasts, then braking
/// within the bounds (agent/fallback.hpp). Every fallback is counted by the caller.
class AgentController {
 public:
  /// `pool`: the OCP's (AgentOcp)
  AgentController(int id, const CoupledAgentModel& model, const AgentOcpSettings& settings,
                  std::unique_ptr<NlpSolver> solver, WorkerPool& pool = WorkerPool::instance());
  int id() const { return id_; }
  AgentOcp& ocp() { return *ocp_; }

  /// Solves with the problem data already placed in ocp().input() (x0, u_prev, references,
  /// obstacles, other agents' volumes).
  AgentStepResult step();
  /// Brakes without solving (the fallback's second stage), from the data in ocp().input()
  /// (x0, u_prev): what the agent applies while the team holds. The next step() starts from
  /// the measured state.
  AgentStepResult brake();
  /// The current plan as a message (object trajectory included for the leader).
  Prediction prediction(int sample, double stamp);
  /// The inputs of the plan being executed for this instant and the next ones: u_0..u_{K-1},
  /// K = N minus the instants the plan was already shifted (a fallback), each projected onto
  /// the input box; empty without a plan (after braking). What the plant's plan keeper applies
  /// while this agent's later inputs are late (agent/plan_keeper.hpp).
  std::vector<VecT<double>> plannedInputs() const;
  /// `instants` sampling instants passed without a step (the agent was stalled): the plan is
  /// shifted by that many stages, and dropped when nothing of it is left, so that the next
  /// step's warm start and fallback start from the present.
  void elapse(int instants);

 private:
  VecT<double> brakeInput();
  /// The safety filter of the brake (agent/fallback.hpp, nearestSafeInput): u_b changed as
  /// little as possible so that the one-step prediction x_1 = Phi(x_0, u) of every state
  /// constraint of node 1 (path rows: clearances, the followers' rows, det(J J^T), the arm
  /// speed; joint position and speed bounds), linearized about Phi(x_0, u_b), is no worse than
  /// its bound, or than its value at x_0 where x_0 is already outside. Returns u_b when no
  /// linearized row is violated by it or the filter does not reduce the worst violation.
  VecT<double> safeBrake(const VecT<double>& u_b);
  VecT<double> filteredBrake(const VecT<double>& u_b);  ///< safeBrake's work (may throw)
  /// The braking motion the agent predicts, and transmits, while it has no plan (issue 16):
  /// from the measured x_0, its joint speeds falling linearly to rest at t_N (qd_k = (1 - k/N)
  /// qd_0) and its positions their integral, the stop its brake aims at. A kinematic
  /// prediction, not a rollout of the brake law: near a singularity the agent's task-space
  /// model is ill-conditioned, and a rollout there predicted motions its followers could not
  /// track (measured on tests/data/north_lower.yaml). Before, a braking leader transmitted x_0
  /// at every node with its present velocity: its followers then tracked that velocity.
  void predictBrake();

  int id_;
  std::unique_ptr<AgentOcp> ocp_;
  std::unique_ptr<NlpSolver> solver_;
  std::unique_ptr<CoupledAgentData> data_;  ///< for residuals and messages, allocated once
  RecedingPlan plan_;  ///< the plan being executed (solution or shifted fallback)
  /// predictBrake's nodes x_0..x_N (empty: no braking motion predicted since the last plan)
  std::vector<VecX<double>> brake_states_;
  long sequence_ = 0;
};

}  // namespace cotrans
