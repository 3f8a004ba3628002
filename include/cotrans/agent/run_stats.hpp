// One agent's record of each sampling instant, and its statistics over a run. Every path that
// runs agents makes a SolveRecord per agent and instant and appends it with
// AgentRunStats::append: the in-process decentralized loop, the DDS plant (from the statuses
// the agent processes send), the centralized controller, and the plant's own inputs for a robot
// without its agent's input. So the four paths count alike (docs/outputs.md, solves.csv).
#pragma once

#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "cotrans/agent/agent_controller.hpp"
#include "cotrans/agent/centralized_controller.hpp"
#include "cotrans/agent/fallback.hpp"
#include "cotrans/agent/messages.hpp"
#include "cotrans/solver/nlp.hpp"

namespace cotrans {

/// Where an agent's input at one sampling instant came from (solves.csv's `fallback` column):
/// its solve, the solver fallback it applied, a hold of the team, or, without the agent's input,
/// the plant (its plan keeper, its stop, its brake), or the robot was passive (a dead agent's).
enum class InputSource {
  kSolve,        ///< "none": the solve's first input
  kRecovery,     ///< "recovery": the recovery solve's (FallbackKind::kRecovery)
  kShiftedPlan,  ///< "shifted-plan"
  kBrake,        ///< "brake"
  kHold,         ///< "hold": the team held and the agent's hold solve gave the input
  kPlanKeeper,   ///< "plan-keeper": the plant applied the agent's kept plan
  kPlantStop,    ///< "plant-stop": the plant's stop solve for the robot
  kPlantBrake,   ///< "plant-brake"
  kPassive       ///< "passive": a dead agent's robot, carried by the others
};
const char* toString(InputSource s);
/// The source named by toString; none for any other text.
std::optional<InputSource> inputSourceFromString(std::string_view text);
/// The input source of a controller's solver fallback (kNone: kSolve).
InputSource inputSourceOf(FallbackKind k);
/// Whether an agent's own computation gave the input (kSolve .. kHold), not the plant.
inline bool fromAgent(InputSource s) {
  return s <= InputSource::kHold;
}
/// Whether the input is one of the controller's fallbacks (recovery, shifted plan, brake).
inline bool isFallback(InputSource s) {
  return s == InputSource::kRecovery || s == InputSource::kShiftedPlan || s == InputSource::kBrake;
}

/// One agent's record of one sampling instant.
struct SolveRecord {
  double solve_ms = 0.0, preparation_ms = 0.0, feedback_ms = 0.0;
  /// the background preparation for this solve (in process); none: not known (a DDS status
  /// carries none)
  std::optional<double> prefetch_ms;
  int iterations = 0;
  /// the solver's status; none: nothing was solved (the plant's input, or a passive robot)
  std::optional<SolveStatus> status;
  InputSource source = InputSource::kSolve;
  double tracking_residual = 0.0;  ///< follower: AgentStepResult::tracking_residual
  bool leader_plan_infeasible = false;
};

/// The record of an agent's step: times, iterations, the solver's status and the fallback
/// applied. `hold`: the step was the team's hold (an input of the hold solve is kHold).
SolveRecord solveRecord(const AgentStepResult& r, bool hold = false);
/// The record of a centralized step (no background preparation, no tracking residual).
SolveRecord solveRecord(const CentralizedStepResult& r);
/// The record of an instant without a computation of the agent: the plant's input (kPlanKeeper,
/// kPlantStop, kPlantBrake) or a passive robot (kPassive).
SolveRecord plantRecord(InputSource s);

/// A record in the status an agent process sends (DDS; agent/messages.hpp): times, iterations,
/// solver_status, fallback (toString of the source), infeasible, the tracking residual. The
/// prefetch time is not sent.
void writeRecord(const SolveRecord& r, AgentStatus& s);
/// The record an agent's status carries (the plant's copy of writeRecord's; no prefetch time).
/// A status or fallback text that names none (validateSample refuses such a status) leaves the
/// status empty and the source kSolve.
SolveRecord recordOf(const AgentStatus& s);

struct AgentRunStats {
  std::string role;  ///< "leader", "follower", or "team" (the centralized controller)
  std::vector<double> solve_ms;
  /// real-time iterations: the preparation and feedback parts of solve_ms (0 for other solvers)
  std::vector<double> preparation_ms, feedback_ms;
  /// the preparation done ahead in the background for each solve (AgentOcp::prefetchDynamics),
  /// CPU time wherever it ran; not part of solve_ms. Kept while every record had one (empty for
  /// a DDS run).
  std::vector<double> prefetch_ms;
  std::vector<int> iterations;
  std::vector<double> tracking_residual;  ///< follower: per sampling instant
  /// the solver's status per sampling instant (none: nothing solved; statusName)
  std::vector<std::optional<SolveStatus>> status;
  std::vector<InputSource> source;  ///< where the input came from per instant
  int infeasible = 0;               ///< solves reported infeasible
  int failures = 0;                 ///< solves not usable (any reason)
  int fallbacks = 0;                ///< samples on the fallback input
  int brakes = 0;                   ///< fallbacks that braked (no plan left)
  int recoveries = 0;               ///< fallbacks that applied a recovery solve (or: recovery)
  int infeasible_leader_plans = 0;  ///< follower: leader plans it could not follow
  double max_tracking_residual = 0.0;
  /// The cost unit of this agent's solves (sim/cost_unit.hpp): one computeAgentTerms of its
  /// robot in doubles, measured in the run's process, s; for the centralized controller the
  /// mean over the team's robots. 0: not measured.
  double model_evaluation_s = 0.0;

  /// Appends one instant: every per-instant series and the counts.
  void append(const SolveRecord& r);
  int instants() const { return static_cast<int>(source.size()); }
  /// solves.csv's status column at instant k: the solver's status, else "no-input" (the
  /// plant's input) or "passive".
  const char* statusName(std::size_t k) const;
};

}  // namespace cotrans
