#include "generate_command.hpp"

#include <fstream>
#include <iomanip>
#include <iostream>
#include <sstream>
#include <stdexcept>

#include "cotrans/io/scenario_yaml.hpp"

namespace cotrans::app {

void addGenerateOptions(CLI::App* cmd, GenerateCommandOptions& o) {
  cmd->add_option("--seed", o.seed, "seed of the draws (0 to 4294967295)")
      ->required()
      ->check(CLI::Range(std::int64_t{0}, std::int64_t{4294967295}));
  cmd->add_option("--agents", o.generator.agents, "team size (default: drawn from 2 to 5)")
      ->check(CLI::Range(kGeneratorMinAgents, kGeneratorMaxAgents));
  cmd->add_option("--obstacles", o.generator.obstacles,
                  "number of obstacles (default: drawn from 0 to 3)")
      ->check(CLI::Range(0, kGeneratorMaxObstacles));
  cmd->add_option("--duration", o.generator.duration, "simulated seconds of the scenario")
      ->capture_default_str()
      ->check(CLI::Range(1.0, 1e5));
  cmd->add_option("--out", o.out, "output YAML file (default: standard output)");
}

int runGenerate(const GenerateCommandOptions& o) {
  GenerationReport report;
  const ScenarioSpec spec =
      generateScenario(static_cast<std::uint32_t>(o.seed), o.generator, &report);
  // the command that makes this file again (whatever --out was)
  std::ostringstream cmd;
  cmd << "cotrans generate --seed " << o.seed;
  if (o.generator.agents > 0) cmd << " --agents " << o.generator.agents;
  if (o.generator.obstacles >= 0) cmd << " --obstacles " << o.generator.obstacles;
  if (o.generator.duration != GeneratorOptions{}.duration)
    cmd << " --duration " << std::setprecision(17) << o.generator.duration;
  const Scenario sc = buildScenario(spec, spec.name);
  std::string kinds;
  for (GeneratedObstacleKind k : report.obstacle_kinds)
    kinds += (kinds.empty() ? "" : ", ") + std::string(obstacleKindName(k));
  if (kinds.empty()) kinds = "none";
  const std::string text = "# " + spec.name + ": a random feasible scenario, `" + cmd.str() +
                           "` (docs/generated-scenarios.md)\n" + "# " +
                           std::to_string(spec.agents.size()) + " agents, obstacles: " + kinds +
                           "; draw " + std::to_string(report.attempts) + "\n" + scenarioToYaml(sc);
  if (o.out.empty()) {
    std::cout << text;
    return 0;
  }
  std::ofstream f(o.out, std::ios::binary);
  if (!f) throw std::runtime_error("--out: cannot write '" + o.out + "'");
  f << text;
  f.close();
  if (!f) throw std::runtime_error("--out: writing '" + o.out + "' failed");
  return 0;
}

}  // namespace cotrans::app
