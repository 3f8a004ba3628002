// The machine-independent cost unit (issue 20; docs/measurements.md, "Cost in model
// evaluations"). Absolute times move by 4x or more between machines of one kind, so solve times
// are also reported divided by the wall time of one evaluation of the agent's own terms,
// computeAgentTerms (eq. manipulator task space dynamics: kinematics, J, J' qd, B, h, g_q and
// the task-space M_i, C_i v_i, g_i) in doubles, on the same robot, measured in the same
// process. A solve of "300 model evaluations" costs as much as 300 such evaluations there.
#pragma once

#include <string>
#include <vector>

#include "cotrans/model/robot.hpp"
#include "cotrans/sim/scenario.hpp"

namespace cotrans {

struct EvaluationCostSettings {
  /// What is timed: wall-clock time (to divide wall times by, as summary.json's solve times),
  /// or the calling thread's CPU time (to divide CPU times by: less sensitive to other load on
  /// the machine, as the benchmarks' counters).
  enum class Clock { kWall, kThreadCpu };
  Clock clock = Clock::kWall;
  int batches = 9;         ///< timed batches; the result is their median
  double batch_s = 1e-3;   ///< each batch runs at least this long (its size is calibrated once)
  double warmup_s = 2e-4;  ///< untimed evaluations first (caches, branch predictors, clocks)
};

/// The time in seconds (settings.clock) of one computeAgentTerms(robot, d, q, qd) in doubles:
/// the median over settings.batches batches of the mean time per evaluation in the batch. q, qd:
/// nq values.
double agentTermsEvaluationSeconds(const RobotModel& robot, const VecJ<double>& q,
                                   const VecJ<double>& qd, const EvaluationCostSettings& s = {});

/// Seconds on the clock (a steady wall clock, or this thread's CPU time) since an arbitrary
/// origin.
double clockSeconds(EvaluationCostSettings::Clock clock);

/// The unit of each agent of the scenario: its robot at its start configuration q0 with every
/// joint moving at 0.1 (rad/s or m/s; the cost does not depend on the values, only on the
/// robot). One value per agent, in seconds.
std::vector<double> agentEvaluationSeconds(const Scenario& scenario,
                                           const EvaluationCostSettings& s = {});

/// What the processor is, from /proc/cpuinfo's "model name" (lscpu's "Model name"), and the
/// number of processors the process sees; "unknown" where there is none.
struct MachineInfo {
  std::string cpu = "unknown";
  int cores = 0;
};
MachineInfo machineInfo();

}  // namespace cotrans
