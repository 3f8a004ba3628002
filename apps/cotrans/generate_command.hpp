#pragma once

#include <cstdint>
#include <string>

#include <CLI/CLI.hpp>

#include "cotrans/io/scenario_generator.hpp"

namespace cotrans::app {

struct GenerateCommandOptions {
  std::int64_t seed = 0;  ///< 0 to 2^32 - 1 (checked by the option)
  GeneratorOptions generator;
  std::string out;  ///< empty: standard output
};

/// Adds the `generate` subcommand's options to `cmd`.
void addGenerateOptions(CLI::App* cmd, GenerateCommandOptions& o);

/// `cotrans generate --seed S [--agents N] [--obstacles K] [--duration D] [--out FILE]`: writes
/// the effective YAML of generateScenario(S) (docs/generated-scenarios.md). Returns 0; a failed
/// generation throws ScenarioError, an unwritable file std::runtime_error (the CLI exits 2).
int runGenerate(const GenerateCommandOptions& o);

}  // namespace cotrans::app
