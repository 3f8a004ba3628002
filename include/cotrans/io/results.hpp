// Writers of a closed-loop run's outputs: summary.json (scalars of the run, per-agent solver
// statistics, the scenario's obstacles, start and goal) and trajectory.csv (one row per logged
// TrajectorySample). docs/outputs.md documents every field and column with its unit.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "cotrans/io/scenario.hpp"
#include "cotrans/sim/closed_loop.hpp"

namespace cotrans {

/// Writes summary.json. Extrema that never saw a pair (1e9 / -1e9 sentinels of RunResult) and
/// "never converged" are written as null. Throws std::runtime_error if the file cannot be
/// written.
void writeSummaryJson(const Scenario& scenario, const RunResult& result,
                      const std::filesystem::path& path);

/// Writes trajectory.csv: a header line, then one row per logged sample (comma-separated, no
/// index column; numpy.genfromtxt(names=True) and pandas.read_csv read it). Besides the
/// sample's fields it writes each agent's end-effector and base positions (forward kinematics of
/// the logged q). Throws std::runtime_error if the file cannot be written.
/// One row per sampling instant and solver (agent, or the centralized controller): t, solver
/// index (1 = leader), role, solve_ms, iterations, status, fallback, tracking_residual.
void writeSolvesCsv(const Scenario& scenario, const RunResult& result,
                    const std::filesystem::path& path);

void writeTrajectoryCsv(const Scenario& scenario, const RunResult& result,
                        const std::filesystem::path& path);

/// The column names of trajectory.csv for this scenario, in order.
std::vector<std::string> trajectoryCsvColumns(const Scenario& scenario);

/// Nearest-rank percentile of v, p in [0, 1] (0 for an empty vector).
double percentile(std::vector<double> v, double p);

}  // namespace cotrans
