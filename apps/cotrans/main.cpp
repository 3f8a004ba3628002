// cotrans command-line tool.
#include <iostream>
#include <utility>

#include <CLI/CLI.hpp>

#include "check_command.hpp"
#include "cli_values.hpp"
#include "cotrans/io/scenario_yaml.hpp"
#include "cotrans/model/mjcf.hpp"
#include "cotrans/sim/closed_loop.hpp"
#include "cotrans/sim/scenario.hpp"
#include "dds_commands.hpp"
#include "generate_command.hpp"
#include "model_check.hpp"
#include "run_command.hpp"

int main(int argc, char** argv) {
  using cotrans::app::addInteger;
  using cotrans::app::addNumber;
  CLI::App app{"cotrans: decentralized cooperative object transportation with NMPC"};
  app.require_subcommand(0, 1);

  cotrans::app::ModelCheckOptions mc;
  CLI::App* check_model =
      app.add_subcommand("check-model",
                         "Check the multibody model of the paper's example (kinematics, IK, "
                         "dynamics against MuJoCo, energy of the closed-chain plant)");
  addInteger(check_model, "--mujoco-states", mc.mujoco_states, 1, 100000,
             "random states per robot");
  addNumber(check_model, "--energy-seconds", mc.energy_seconds, 0.01, 1000.0,
            "length of the energy run");

  int agent = 1;
  CLI::App* mjcf =
      app.add_subcommand("mjcf", "Print the MuJoCo MJCF of one agent of the paper's example");
  addInteger(mjcf, "--agent", agent, 1, 3, "agent index (1-3)");

  std::string check_file;
  CLI::App* check =
      app.add_subcommand("check", "Validate a scenario file and print what it derives");
  check->add_option("SCENARIO", check_file, "scenario YAML file")->required();
  cotrans::app::CheckOptions check_options;
  check->add_option("--write-scenario", check_options.write_scenario,
                    "also write the effective scenario (every default filled in) to this file, "
                    "- for standard output (then only the scenario is printed)");
  CLI::Option* expand = check->add_flag(
      "--expand-robots", check_options.expand_robots,
      "with --write-scenario: write every preset robot as its `type: chain` description");

  double duration = -1.0;
  cotrans::app::RunOptions ro;
  std::string run_file;
  CLI::App* run = app.add_subcommand("run", "Run a scenario (default: the paper's) in closed loop");
  run->add_option("SCENARIO", run_file, "scenario YAML file (default: the built-in paper.yaml)");
  addNumber(run, "--duration", duration, 0.1, 1e5, "simulated seconds (default: the scenario's)");
  run->add_option("--controller", ro.controller, "decentralized (the paper's) or centralized")
      ->check(CLI::IsMember({"decentralized", "centralized"}));
  run->add_option("--solver", ro.solver, "NLP solver")->check(cotrans::app::solverName());
  run->add_option("--out", ro.out_dir,
                  "output directory (default: out/<scenario>-<controller>): summary.json, "
                  "trajectory.csv, figures; must be new or empty unless --overwrite");
  run->add_flag("--overwrite", ro.overwrite,
                "--out may hold a previous run: its outputs there are removed first (other "
                "files are kept)");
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
  double plant_dt = -1.0;
  addNumber(run, "--plant-dt", plant_dt, 1e-6, 10.0,
            "overrides the scenario's plant_dt [s]: the plant's step and the grid on which "
            "every constraint is checked (dt must stay a whole multiple of it)");
  double speed_margin = -1.0;
  addNumber(run, "--speed-margin", speed_margin, 0.0, 0.99,
            "overrides the scenario's controller.speed_margin (tightening of every speed "
            "bound inside the OCPs, e.g. against a faulty network)");
  std::string transport = "in-process";
  run->add_option("--transport", transport,
                  "in-process (one process) or dds (the plant and every agent as processes)")
      ->check(CLI::IsMember({"in-process", "dds"}));
  cotrans::DdsTeamOptions dds;
  cotrans::app::TeamLaunch launch;
  cotrans::app::addDdsOptions(run, dds);
  addInteger(run, "--kill-agent", launch.kill.agent, 1, cotrans::kMaxAgents,
             "kill this agent (1-based) during the run: dds with SIGKILL (--kill-after), in "
             "process at a simulated time (--kill-at); the team fails over to the next agent");
  double kill_at = -1.0, restart_at = -1.0;
  addNumber(run, "--kill-at", kill_at, 0.0, 1e5,
            "simulated time at which --kill-agent dies [s]; the team fails over (dds: the victim "
            "kills itself with SIGKILL, every process runs with --failover)");
  addNumber(run, "--restart-at", restart_at, 0.0, 1e5,
            "simulated time at which the killed agent restarts and rejoins as the "
            "lowest-priority follower [s] (default: never)");
  addNumber(run, "--kill-after", launch.kill.kill_after_s, 0.0, 1e5,
            "dds: wall seconds after the start at which --kill-agent is killed (with --pace: "
            "the simulated time)");
  addNumber(run, "--restart-after", launch.kill.restart_after_s, 0.0, 1e5,
            "dds: restart the killed agent this many wall seconds later (default: never; with "
            "--pace: simulated seconds)");
  addNumber(run, "--run-timeout", launch.run_timeout_s, 0.1, 1e7,
            "dds: wall-clock bound of the whole team [s] (default 60 + 20 x duration)");

  // the processes of the DDS team (started by `run --transport dds`, or by hand on other hosts)
  int agent_id = 0;
  std::string agent_file;
  double agent_duration = -1.0;
  cotrans::DdsTeamOptions agent_dds;
  CLI::App* agent_cmd = app.add_subcommand("agent", "Run one agent's NMPC as a process on DDS");
  addInteger(agent_cmd, "--id", agent_id, 1, cotrans::kMaxAgents, "agent index (1 = the leader)")
      ->required();
  agent_cmd->add_option("SCENARIO", agent_file, "scenario YAML file (default: the built-in)");
  addNumber(agent_cmd, "--duration", agent_duration, 0.1, 1e5, "simulated seconds");
  agent_cmd->add_option("--solver", agent_dds.solver, "NLP solver")
      ->check(cotrans::app::solverName());
  double agent_speed_margin = -1.0;
  addNumber(agent_cmd, "--speed-margin", agent_speed_margin, 0.0, 0.99,
            "overrides controller.speed_margin");
  cotrans::app::addDdsOptions(agent_cmd, agent_dds);
  double agent_kill_at = -1.0;
  addNumber(agent_cmd, "--kill-at", agent_kill_at, 0.0, 1e5,
            "kill this process (SIGKILL) at the first state of this simulated time [s] (what "
            "run --kill-agent does with --pace)");
  addNumber(agent_cmd, "--join-at", agent_dds.join_at_s, 0.0, 1e5,
            "a restarted agent: join the running team at the first state of this simulated time "
            "[s], silent before (what run --restart-at does over dds)");
  agent_cmd->add_option("--enclave", agent_dds.security_enclave,
                        "with --security: the keystore's enclave (default cotrans/agent_I)");
  std::string plant_file;
  double plant_duration = -1.0;
  cotrans::DdsTeamOptions plant_dds;
  cotrans::app::RunOptions plant_ro;
  CLI::App* plant_cmd = app.add_subcommand(
      "plant", "Run the plant as a process on DDS: publishes the measured states, writes the run");
  plant_cmd->add_option("SCENARIO", plant_file, "scenario YAML file (default: the built-in)");
  addNumber(plant_cmd, "--duration", plant_duration, 0.1, 1e5, "simulated seconds");
  plant_cmd->add_option("--solver", plant_dds.solver, "the agents' NLP solver (recorded)")
      ->check(cotrans::app::solverName());
  plant_cmd->add_option("--out", plant_ro.out_dir, "output directory");
  plant_cmd->add_flag("--overwrite", plant_ro.overwrite,
                      "--out may hold a previous run: its outputs there are removed first");
  plant_cmd->add_flag("--no-plots", plant_ro.no_plots, "do not make the figures");
  double plant_speed_margin = -1.0;
  addNumber(plant_cmd, "--speed-margin", plant_speed_margin, 0.0, 0.99,
            "overrides controller.speed_margin");
  cotrans::app::addDdsOptions(plant_cmd, plant_dds);
  addNumber(plant_cmd, "--rejoin-at", plant_dds.rejoin_at_s, 0.0, 1e5,
            "lock-step: at the first instant of this simulated time also wait for the inputs of "
            "the passive agents (a restarted agent rejoins then: run --restart-at)");
  plant_cmd->add_option("--enclave", plant_dds.security_enclave,
                        "with --security: the keystore's enclave (default cotrans/plant)");

  std::string bench_file, bench_out, bench_solver = "ipopt";
  double bench_duration = -1.0;
  CLI::App* bench = app.add_subcommand(
      "bench",
      "Run the decentralized and the centralized controller on one scenario and compare "
      "their wall times");
  bench->add_option("SCENARIO", bench_file,
                    "scenario YAML file (default: the built-in paper.yaml)");
  addNumber(bench, "--duration", bench_duration, 0.1, 1e5,
            "simulated seconds (default: the scenario's)");
  bench->add_option("--out", bench_out,
                    "output directory (default: out/<scenario>-bench); must be new or empty "
                    "unless --overwrite");
  bool bench_overwrite = false;
  bench->add_flag("--overwrite", bench_overwrite, "--out may hold a previous bench.json");
  bench->add_option("--solver", bench_solver, "NLP solver of both controllers")
      ->check(cotrans::app::solverName());

  cotrans::app::GenerateCommandOptions gen;
  CLI::App* generate = app.add_subcommand(
      "generate", "Write a random feasible scenario (seeded; docs/generated-scenarios.md)");
  cotrans::app::addGenerateOptions(generate, gen);

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int rc = app.exit(e);
    return rc == 0 ? 0 : 2;  // usage errors exit 2
  }

  try {
    // a build without Ipopt keeps ipopt the default and refuses it, naming the option
    // (docs/solvers.md, "Without Ipopt")
    if (*agent_cmd)
      cotrans::app::requireSolver("--solver", agent_dds.solver);
    else if (*plant_cmd)
      cotrans::app::requireSolver("--solver", plant_dds.solver);
    else if (*bench)
      cotrans::app::requireSolver("--solver", bench_solver);
    else if (*run)
      cotrans::app::requireSolver("--solver", ro.solver);
    else if (app.get_subcommands().empty())
      cotrans::app::requireSolver("cotrans run --solver", ro.solver);
    auto load = [](const std::string& file, double d, double margin = -1.0) {
      cotrans::Scenario sc =
          file.empty() ? cotrans::paperScenario() : cotrans::loadScenarioFile(file);
      if (margin >= 0.0) {
        cotrans::ScenarioSpec spec = sc.spec();
        spec.controller.speed_margin = margin;
        sc = cotrans::buildScenario(spec, sc.source());
      }
      if (d > 0) {
        cotrans::app::checkDuration("--duration", d, sc.dt());
        cotrans::ScenarioSpec spec = sc.spec();
        spec.duration = d;
        sc = cotrans::buildScenario(spec, sc.source());
      }
      return sc;
    };
    // the stall's times and factor mean nothing without the stalled agent
    for (const auto& [cmd, st] : {std::pair<CLI::App*, const cotrans::StallFault*>{run, &dds.stall},
                                  {agent_cmd, &agent_dds.stall},
                                  {plant_cmd, &plant_dds.stall}})
      if (*cmd && st->agent < 0)
        cotrans::app::refuseOptions(cmd, {"--stall-at", "--stall-for", "--stall-factor"},
                                    "needs --stall-agent");
    if (*run) {
      // options of the other transport are refused, not ignored
      if (transport == "dds") {
        cotrans::app::refuseOptions(run, {"--plant-dt", "--plant"},
                                    "not available with --transport dds (the plant process "
                                    "reads the scenario file; set it there)");
        cotrans::app::refuseOptions(run, {"--video"}, "not available with --transport dds");
        if (launch.kill.agent == 0)
          cotrans::app::refuseOptions(
              run, {"--kill-after", "--restart-after", "--kill-at", "--restart-at"},
              "needs --kill-agent");
        if (kill_at >= 0.0) {
          // the kill fault in simulated time, with failover (docs/transport.md, "Failover")
          cotrans::app::refuseOptions(run, {"--kill-after", "--restart-after"},
                                      "not together with --kill-at (simulated times)");
          if (dds.stall.any())
            throw std::invalid_argument("--kill-agent: not together with --stall-agent");
          launch.kill.kill_at_s = kill_at;
          launch.kill.restart_at_s = restart_at;
          if (restart_at >= 0.0 && !(restart_at > kill_at))
            throw std::invalid_argument("--restart-at: a simulated time after --kill-at expected");
          dds.failover = true;
        } else if (restart_at >= 0.0) {
          throw std::invalid_argument("--restart-at: needs --kill-at");
        }
      } else {
        cotrans::app::refuseOptions(run, cotrans::app::ddsOnlyRunOptions(),
                                    "applies to --transport dds only");
        if (launch.kill.agent > 0 && kill_at < 0.0)
          throw std::invalid_argument("--kill-agent: in process it needs --kill-at");
        if (launch.kill.agent == 0)
          cotrans::app::refuseOptions(run, {"--kill-at", "--restart-at"}, "needs --kill-agent");
      }
      cotrans::Scenario sc = load(run_file, duration, speed_margin);
      dds.stall.validate(sc.team().agents());  // before any output directory or process
      if (dds.stall.any() && ro.controller != "decentralized")
        throw std::invalid_argument(
            "--stall-agent: the stall fault applies to the decentralized controller's agents");
      if (!plant.empty()) {
        cotrans::ScenarioSpec spec = sc.spec();
        spec.plant.type = plant;
        sc = cotrans::buildScenario(spec, sc.source());
      }
      if (plant_dt > 0.0) {
        if (transport == "dds")
          throw std::invalid_argument(
              "--plant-dt: with --transport dds the plant process reads plant_dt from the "
              "scenario file; set it there");
        cotrans::ScenarioSpec spec = sc.spec();
        spec.plant_dt = plant_dt;
        sc = cotrans::buildScenario(spec, sc.source() + " with --plant-dt");
      }
      if (transport == "dds") {
        if (!plant.empty())
          throw std::invalid_argument(
              "--plant: with --transport dds the plant process reads plant.type from the "
              "scenario file; set it there");
        if (ro.video) throw std::invalid_argument("--video is not available with --transport dds");
        if (ro.controller != "decentralized")
          throw std::invalid_argument("--transport dds runs the decentralized controller only");
        dds.solver = ro.solver;
        launch.scenario_file = run_file;
        launch.duration = duration;
        launch.speed_margin = speed_margin;
        return cotrans::app::runTeamProcesses(sc, launch, ro, dds);
      }
      ro.stall = dds.stall;
      ro.carry_margin = dds.carry_margin;
      if (launch.kill.agent > 0) {
        ro.kill.agent = launch.kill.agent - 1;
        ro.kill.at_s = kill_at;
        if (restart_at >= 0.0) ro.kill.restart_at_s = restart_at;
        ro.kill.validate(sc.team().agents());
        if (ro.controller != "decentralized")
          throw std::invalid_argument(
              "--kill-agent: the kill fault applies to the decentralized controller's agents");
        if (ro.stall.any())
          throw std::invalid_argument("--kill-agent: not together with --stall-agent in process");
      }
      return cotrans::app::runScenario(sc, ro);
    }
    if (*agent_cmd) {
      const cotrans::Scenario sc = load(agent_file, agent_duration, agent_speed_margin);
      if (agent_id > sc.team().agents())
        throw std::invalid_argument("--id: 1.." + std::to_string(sc.team().agents()) +
                                    " expected, got " + std::to_string(agent_id));
      return cotrans::app::runAgentCommand(sc, agent_id - 1, agent_dds, agent_kill_at);
    }
    if (*plant_cmd) {
      const cotrans::Scenario sc = load(plant_file, plant_duration, plant_speed_margin);
      plant_ro.solver = plant_dds.solver;
      return cotrans::app::runPlantCommand(sc, plant_dds, plant_ro);
    }
    if (*check) {
      if (*expand && check_options.write_scenario.empty())
        throw std::invalid_argument("--expand-robots: needs --write-scenario");
      return cotrans::app::runCheck(check_file, check_options);
    }
    if (*generate) return cotrans::app::runGenerate(gen);
    if (*render) return cotrans::app::renderRun(render_dir);
    if (*bench) {
      cotrans::Scenario sc =
          bench_file.empty() ? cotrans::paperScenario() : cotrans::loadScenarioFile(bench_file);
      if (bench_duration > 0) {
        cotrans::app::checkDuration("--duration", bench_duration, sc.dt());
        cotrans::ScenarioSpec spec = sc.spec();
        spec.duration = bench_duration;
        sc = cotrans::buildScenario(spec, sc.source());
      }
      return cotrans::app::runBench(sc, bench_out, bench_solver, bench_overwrite);
    }
    if (*mjcf) {
      const cotrans::Scenario sc = cotrans::paperScenario();
      std::cout << cotrans::robotToMjcf(sc.team().robots[static_cast<std::size_t>(agent - 1)]);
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
