// Scenario files: YAML text <-> ScenarioSpec -> Scenario. The format is documented field by field
// in docs/scenario-format.md. Numbers may be written as arithmetic expressions of decimal
// literals, `pi` and `sqrt(...)` (e.g. `-(1.5 + sqrt(2)/2)`, `pi/4`), so that the paper's exact
// values can be written exactly; `.inf` is accepted where a bound may be infinite.
#pragma once

#include <cstdint>
#include <string>

#include "cotrans/sim/scenario.hpp"

namespace cotrans {

/// Reads and builds a scenario file. Throws ScenarioError naming the file, the field path and
/// what was expected (also when the file cannot be read).
Scenario loadScenarioFile(const std::string& path);

/// Same for YAML text; `source_name` stands for the file name in error messages.
Scenario loadScenarioString(const std::string& yaml, const std::string& source_name);

/// Only the parsing step: the description, with every default filled in, not yet validated.
ScenarioSpec parseScenarioSpec(const std::string& yaml, const std::string& source_name);

/// How scenarioToYaml writes a scenario.
struct YamlOptions {
  /// Write every preset robot (planar_mobile_manipulator, floating_base_manipulator) as the
  /// `type: chain` description it stands for (expandRobotPresets): the same robots, as data.
  bool expand_robots = false;
};

/// The effective scenario as YAML: every field written, defaults filled in, the derived grasps
/// and start configurations written out, numbers in shortest round-trip form, through yaml-cpp's
/// emitter. Loading the text again gives the same scenario, and writing that one the same text.
std::string scenarioToYaml(const Scenario& scenario, const YamlOptions& options = {});

/// The paper's Section 5 example with our documented choices (docs/model.md): the shipped
/// scenarios/paper.yaml, embedded at build time.
Scenario paperScenario();
/// The text of the embedded scenarios/paper.yaml.
const char* paperScenarioYaml();

/// The 64-bit FNV-1a hash of scenarioToYaml(scenario), the effective scenario with every field:
/// every process of a DDS team announces it and refuses samples and peers with another one
/// (DdsTeamOptions::scenario_digest).
std::uint64_t scenarioDigest(const Scenario& scenario);

}  // namespace cotrans
