// libFuzzer target: YAML text -> parsed, validated, built scenario (parseScenarioSpec,
// buildScenario), then the effective scenario it writes must load again. A ScenarioError is the
// expected answer to bad input; anything else escaping (another exception, a crash, a sanitizer
// report, a hang) is a finding. Build and run: fuzz/run.sh (docs/scenario-format.md, "Fuzzing").
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "cotrans/io/scenario_limits.hpp"
#include "cotrans/io/scenario_yaml.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  cotrans::Scenario sc;
  try {
    sc = cotrans::loadScenarioString(text, "fuzz.yaml");
  } catch (const cotrans::ScenarioError&) {
    return 0;
  }
  // a valid scenario: its effective YAML (every default written out) is valid too
  const std::string effective = cotrans::scenarioToYaml(sc);
  try {
    (void)cotrans::loadScenarioString(effective, "effective.yaml");
  } catch (const cotrans::ScenarioError& e) {
    std::fprintf(stderr, "the effective scenario of a valid input does not load: %s\n%s\n",
                 e.what(), effective.c_str());
    std::abort();
  }
  return 0;
}
