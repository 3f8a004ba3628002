// Writers of a closed-loop run's outputs: summary.json (scalars of the run, per-agent solver
// statistics, the scenario's obstacles, start and goal) and trajectory.csv (one row per logged
// TrajectorySample). docs/outputs.md documents every field and column with its unit.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "cotrans/sim/closed_loop.hpp"
#include "cotrans/sim/scenario.hpp"

namespace cotrans {

/// Which extrema of a run had something to measure; the others are missing (null in
/// summary.json, "n/a" when printed), whatever the sentinel RunResult holds for them.
struct MeasuredExtrema {
  bool any = false;          ///< at least one sample was logged
  bool obstacle = false;     ///< obstacle clearance, separation and c(x_O): an obstacle exists
  bool agent_pair = false;   ///< inter-agent ones: two agents with volumes
  bool arm_speed = false;    ///< arm-speed margin: some agent has an arm-speed bound
  bool torque = false;       ///< torque margin: some joint has a finite effort_limit
  bool torque_rate = false;  ///< torque-rate margin: some joint has a finite effort_rate_limit
};
MeasuredExtrema measuredExtrema(const Scenario& scenario, const RunResult& result);

/// Writes summary.json (atomically: a temporary file in the same directory, then renamed).
/// null means missing and nothing else: an extremum with nothing to measure (no obstacle, fewer
/// than two agents with volumes, no arm-speed bound) and time_to_converge_s of a run that never
/// converged. Measured values are written as they are, however large; a non-finite one (an
/// infinite bound) as the string "inf", "-inf" or "nan". Throws std::runtime_error if the file
/// cannot be written.
void writeSummaryJson(const Scenario& scenario, const RunResult& result,
                      const std::filesystem::path& path);
/// The text writeSummaryJson writes (2-space indented JSON, keys in file order, a final
/// newline): for callers that want the summary without a file (the Python bindings).
std::string summaryJson(const Scenario& scenario, const RunResult& result);

/// Writes trajectory.csv (atomically, as summary.json): a header line, then one row per logged
/// sample (comma-separated, no index column; numpy.genfromtxt(names=True) and pandas.read_csv read
/// it). Besides the sample's fields it writes each agent's end-effector and base positions (forward
/// kinematics of the logged q). Throws std::runtime_error if the file cannot be written. Writes
/// solves.csv (atomically): one row per sampling instant and solver (agent, or the centralized
/// controller): t, solver index (1 = leader), role, solve_ms, iterations, status, fallback,
/// tracking_residual.
void writeSolvesCsv(const Scenario& scenario, const RunResult& result,
                    const std::filesystem::path& path);

void writeTrajectoryCsv(const Scenario& scenario, const RunResult& result,
                        const std::filesystem::path& path);

/// Writes plans.csv (atomically): one row per recorded plan (RunResult::plans) and horizon node
/// k = 0..N: t (the instant the plan starts at), agent (1-based), node k, the predicted
/// end-effector position pE_x, pE_y, pE_z and the object position it predicts through its grasp
/// pO_x, pO_y, pO_z (forward kinematics of the planned q^_k).
void writePlansCsv(const Scenario& scenario, const RunResult& result,
                   const std::filesystem::path& path);

/// The column names of trajectory.csv for this scenario, in order.
std::vector<std::string> trajectoryCsvColumns(const Scenario& scenario);
/// The values of trajectory.csv: one row per logged sample, one column per
/// trajectoryCsvColumns entry (writeTrajectoryCsv prints this table with 12 significant digits).
Eigen::MatrixXd trajectoryTable(const Scenario& scenario, const RunResult& result);

/// Nearest-rank percentile of v, p in [0, 1] (0 for an empty vector).
double percentile(std::vector<double> v, double p);

}  // namespace cotrans
