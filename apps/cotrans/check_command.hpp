#pragma once

#include <string>

namespace cotrans::app {
/// Options of `cotrans check`.
struct CheckOptions {
  /// --write-scenario FILE: also write the effective scenario (scenarioToYaml) to FILE, `-` for
  /// standard output (then nothing else is printed there)
  std::string write_scenario;
  /// --expand-robots: write every preset robot as its `type: chain` description
  bool expand_robots = false;
};

/// `cotrans check SCENARIO`: loads and validates a scenario file and prints what it derives.
/// Returns 0 when valid; an invalid file throws ScenarioError (the CLI exits 2).
int runCheck(const std::string& path, const CheckOptions& options = {});
}  // namespace cotrans::app
