// cotrans command-line tool.
#include <iostream>

#include <CLI/CLI.hpp>

#include "check_command.hpp"
#include "cotrans/io/scenario.hpp"
#include "cotrans/io/scenario_yaml.hpp"
#include "cotrans/model/mjcf.hpp"
#include "cotrans/model/paper_example.hpp"
#include "cotrans/sim/closed_loop.hpp"
#include "model_check.hpp"
#include "run_command.hpp"

int main(int argc, char** argv) {
  CLI::App app{"cotrans: decentralized cooperative object transportation with NMPC"};
  app.require_subcommand(0, 1);

  cotrans::app::ModelCheckOptions mc;
  CLI::App* check_model =
      app.add_subcommand("check-model",
                         "Check the multibody model of the paper's example (kinematics, IK, "
                         "dynamics against MuJoCo, energy of the closed-chain plant)");
  check_model->add_option("--mujoco-states", mc.mujoco_states, "random states per robot")
      ->check(CLI::Range(1, 100000));
  check_model->add_option("--energy-seconds", mc.energy_seconds, "length of the energy run")
      ->check(CLI::Range(0.01, 1000.0));

  int agent = 1;
  CLI::App* mjcf =
      app.add_subcommand("mjcf", "Print the MuJoCo MJCF of one agent of the paper's example");
  mjcf->add_option("--agent", agent, "agent index (1-3)")->check(CLI::Range(1, 3));

  std::string check_file;
  CLI::App* check =
      app.add_subcommand("check", "Validate a scenario file and print what it derives");
  check->add_option("SCENARIO", check_file, "scenario YAML file")->required();

  double duration = -1.0;
  cotrans::app::RunOptions ro;
  std::string run_file;
  CLI::App* run = app.add_subcommand("run", "Run a scenario (default: the paper's) in closed loop");
  run->add_option("SCENARIO", run_file, "scenario YAML file (default: the built-in paper.yaml)");
  run->add_option("--duration", duration, "simulated seconds (default: the scenario's)")
      ->check(CLI::Range(0.1, 1e5));
  run->add_option("--controller", ro.controller, "decentralized (the paper's) or centralized")
      ->check(CLI::IsMember({"decentralized", "centralized"}));
  run->add_option("--solver", ro.solver, "NLP solver")
      ->check(CLI::IsMember(cotrans::availableSolvers()));
  run->add_option("--out", ro.out_dir,
                  "output directory (default: out/<scenario>-<controller>): summary.json, "
                  "trajectory.csv, figures");
  run->add_flag("--no-plots", ro.no_plots, "do not make the figures");
  std::string plant;
  run->add_option("--plant", plant,
                  "plant: rk4 (our closed-chain model) or mujoco (default: the scenario's)")
      ->check(CLI::IsMember({"rk4", "mujoco"}));
  run->add_flag("--video", ro.video, "render key frames and a video of the run at the end");

  std::string render_dir;
  CLI::App* render = app.add_subcommand(
      "render", "Render key frames (PNG) and a video (MP4, GIF) of a finished run directory");
  render->add_option("DIR", render_dir, "run directory (scenario.yaml, trajectory.csv)")
      ->required();

  std::string bench_file, bench_out, bench_solver = "ipopt";
  double bench_duration = -1.0;
  CLI::App* bench = app.add_subcommand(
      "bench",
      "Run the decentralized and the centralized controller on one scenario and compare "
      "their wall times");
  bench->add_option("SCENARIO", bench_file,
                    "scenario YAML file (default: the built-in paper.yaml)");
  bench->add_option("--duration", bench_duration, "simulated seconds (default: the scenario's)")
      ->check(CLI::Range(0.1, 1e5));
  bench->add_option("--out", bench_out, "output directory (default: out/<scenario>-bench)");
  bench->add_option("--solver", bench_solver, "NLP solver of both controllers")
      ->check(CLI::IsMember(cotrans::availableSolvers()));

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int rc = app.exit(e);
    return rc == 0 ? 0 : 2;  // usage errors exit 2
  }

  try {
    if (*run) {
      cotrans::Scenario sc =
          run_file.empty() ? cotrans::paperScenario() : cotrans::loadScenarioFile(run_file);
      if (duration > 0) sc.duration = sc.spec.duration = duration;
      if (!plant.empty()) sc.spec.plant.type = plant;
      return cotrans::app::runScenario(sc, ro);
    }
    if (*check) return cotrans::app::runCheck(check_file);
    if (*render) return cotrans::app::renderRun(render_dir);
    if (*bench) {
      cotrans::Scenario sc =
          bench_file.empty() ? cotrans::paperScenario() : cotrans::loadScenarioFile(bench_file);
      if (bench_duration > 0) sc.duration = sc.spec.duration = bench_duration;
      return cotrans::app::runBench(sc, bench_out, bench_solver);
    }
    if (*mjcf) {
      const cotrans::PaperExample ex = cotrans::makePaperExample();
      std::cout << cotrans::robotToMjcf(ex.team.robots[static_cast<std::size_t>(agent - 1)]);
      return 0;
    }
    if (*check_model) return cotrans::app::runModelCheck(mc);
    // no subcommand: the main job, `cotrans run` on the built-in paper scenario
    return cotrans::app::runScenario(cotrans::paperScenario(), ro);
  } catch (const std::exception& e) {
    std::cerr << "cotrans: error: " << e.what() << "\n";
    return 2;
  }
}
