#pragma once

#include <string>

namespace cotrans::app {
/// `cotrans check SCENARIO`: loads and validates a scenario file and prints what it derives.
/// Returns 0 when valid; an invalid file throws ScenarioError (the CLI exits 2).
int runCheck(const std::string& path);
}  // namespace cotrans::app
