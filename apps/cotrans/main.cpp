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
#include "scaling_command.hpp"
#include "view_command.hpp"

namespace cotrans::app {
namespace {

// each subcommand's parsed values; CLI11 writes into them, so they stay where main made them

struct CheckModelArgs {
  CLI::App* cmd = nullptr;
  ModelCheckOptions options;
};

struct MjcfArgs {
  CLI::App* cmd = nullptr;
  int agent = 1;
};

struct CheckArgs {
  CLI::App* cmd = nullptr;
  std::string file;
  CheckOptions options;
  CLI::Option* expand = nullptr;
};

struct RunArgs {
  CLI::App* cmd = nullptr;
  double duration = -1.0;
  RunOptions ro;
  std::string file;
  std::string plant;
  double plant_dt = -1.0;
  double speed_margin = -1.0;
  std::string transport = "in-process";
  DdsTeamOptions dds;
  TeamLaunch launch;
  double kill_at = -1.0, restart_at = -1.0;
};

struct RenderArgs {
  CLI::App* cmd = nullptr;
  std::string dir;
  std::string renderer = "mujoco";
};

struct ViewArgs {
  CLI::App* cmd = nullptr;
  std::string dir;
  std::string out;
};

struct AgentArgs {
  CLI::App* cmd = nullptr;
  int id = 0;
  std::string file;
  double duration = -1.0;
  DdsTeamOptions dds;
  double speed_margin = -1.0;
  double kill_at = -1.0;
};

struct PlantArgs {
  CLI::App* cmd = nullptr;
  std::string file;
  double duration = -1.0;
  DdsTeamOptions dds;
  RunOptions ro;
  double speed_margin = -1.0;
};

struct BenchArgs {
  CLI::App* cmd = nullptr;
  std::string file, out, solver = "sqp-rti";
  double duration = -1.0;
  bool overwrite = false;
  // --scaling: the scaling study (scaling_command.hpp)
  bool scaling = false, no_plots = false, quiet = false;
  ScalingOptions study;
};

struct GenerateArgs {
  CLI::App* cmd = nullptr;
  GenerateCommandOptions options;
};

void addCheckModelCommand(CLI::App& app, CheckModelArgs& a) {
  a.cmd = app.add_subcommand("check-model",
                             "Check the multibody model of the paper's example (kinematics, IK, "
                             "dynamics against MuJoCo, energy of the closed-chain plant)");
  addInteger(a.cmd, "--mujoco-states", a.options.mujoco_states, 1, 100000,
             "random states per robot");
  addNumber(a.cmd, "--energy-seconds", a.options.energy_seconds, 0.01, 1000.0,
            "length of the energy run");
}

void addMjcfCommand(CLI::App& app, MjcfArgs& a) {
  a.cmd = app.add_subcommand("mjcf", "Print the MuJoCo MJCF of one agent of the paper's example");
  addInteger(a.cmd, "--agent", a.agent, 1, 3, "agent index (1-3)");
}

void addCheckCommand(CLI::App& app, CheckArgs& a) {
  a.cmd = app.add_subcommand("check", "Validate a scenario file and print what it derives");
  a.cmd->add_option("SCENARIO", a.file, "scenario YAML file")->required();
  a.cmd->add_option("--write-scenario", a.options.write_scenario,
                    "also write the effective scenario (every default filled in) to this file, "
                    "- for standard output (then only the scenario is printed)");
  a.expand = a.cmd->add_flag(
      "--expand-robots", a.options.expand_robots,
      "with --write-scenario: write every preset robot as its `type: chain` description");
}

// `run`'s options: the scenario and its overrides, the outputs, the transport and the faults
void addRunCommand(CLI::App& app, RunArgs& a) {
  CLI::App* run = app.add_subcommand("run", "Run a scenario (default: the paper's) in closed loop");
  a.cmd = run;
  run->add_option("SCENARIO", a.file, "scenario YAML file (default: the built-in paper.yaml)");
  addNumber(run, "--duration", a.duration, 0.1, 1e5, "simulated seconds (default: the scenario's)");
  run->add_option("--controller", a.ro.controller, "decentralized (the paper's) or centralized")
      ->check(CLI::IsMember({"decentralized", "centralized"}));
  run->add_option("--solver", a.ro.solver, "NLP solver")->check(solverName());
  run->add_option("--out", a.ro.out_dir,
                  "output directory (default: out/<scenario>-<controller>): summary.json, "
                  "trajectory.csv, figures; must be new or empty unless --overwrite");
  run->add_flag("--overwrite", a.ro.overwrite,
                "--out may hold a previous run: its outputs there are removed first (other "
                "files are kept)");
  run->add_flag("--no-plots", a.ro.no_plots, "do not make the figures");
  run->add_option("--plant", a.plant,
                  "plant: rk4 (our closed-chain model) or mujoco (default: the scenario's)")
      ->check(CLI::IsMember({"rk4", "mujoco"}));
  run->add_flag("--video", a.ro.video, "render key frames and a video of the run at the end");
  run->add_option("--renderer", a.ro.renderer,
                  "--video's frames: mujoco (MuJoCo's renderer, offscreen) or matplotlib (the "
                  "bounding ellipsoids); default mujoco")
      ->check(CLI::IsMember({"mujoco", "matplotlib"}));
  run->add_flag("--quiet,-q", a.ro.quiet,
                "no progress line and no informational lines on stderr; the summary, the files "
                "written, warnings and errors are still printed");
  addNumber(run, "--plant-dt", a.plant_dt, 1e-6, 10.0,
            "overrides the scenario's plant_dt [s]: the plant's step and the grid on which "
            "every constraint is checked (dt must stay a whole multiple of it)");
  addNumber(run, "--speed-margin", a.speed_margin, 0.0, 0.99,
            "overrides the scenario's controller.speed_margin (tightening of every speed "
            "bound inside the OCPs, e.g. against a faulty network)");
  run->add_option("--transport", a.transport,
                  "in-process (one process) or dds (the plant and every agent as processes)")
      ->check(CLI::IsMember({"in-process", "dds"}));
  addDdsOptions(run, a.dds);
  addInteger(run, "--kill-agent", a.launch.kill.agent, 1, kMaxAgents,
             "kill this agent (1-based) during the run: dds with SIGKILL (--kill-after), in "
             "process at a simulated time (--kill-at); the team fails over to the next agent");
  addNumber(run, "--kill-at", a.kill_at, 0.0, 1e5,
            "simulated time at which --kill-agent dies [s]; the team fails over (dds: the victim "
            "kills itself with SIGKILL, every process runs with --failover)");
  addNumber(run, "--restart-at", a.restart_at, 0.0, 1e5,
            "simulated time at which the killed agent restarts and rejoins as the "
            "lowest-priority follower [s] (default: never)");
  addNumber(run, "--kill-after", a.launch.kill.kill_after_s, 0.0, 1e5,
            "dds: wall seconds after the start at which --kill-agent is killed (with --pace: "
            "the simulated time)");
  addNumber(run, "--restart-after", a.launch.kill.restart_after_s, 0.0, 1e5,
            "dds: restart the killed agent this many wall seconds later (default: never; with "
            "--pace: simulated seconds)");
  addNumber(run, "--run-timeout", a.launch.run_timeout_s, 0.1, 1e7,
            "dds: wall-clock bound of the whole team [s] (default 60 + 20 x duration)");
}

void addRenderCommand(CLI::App& app, RenderArgs& a) {
  a.cmd = app.add_subcommand(
      "render", "Render key frames (PNG) and a video (MP4, GIF) of a finished run directory");
  a.cmd->add_option("DIR", a.dir, "run directory (scenario.yaml, trajectory.csv)")->required();
  a.cmd
      ->add_option("--renderer", a.renderer,
                   "mujoco (MuJoCo's renderer offscreen: the links, the object, the obstacles; "
                   "the default) or matplotlib (the bounding ellipsoids, top and side views)")
      ->check(CLI::IsMember({"mujoco", "matplotlib"}));
}

void addViewCommand(CLI::App& app, ViewArgs& a) {
  a.cmd = app.add_subcommand(
      "view", "Write one self-contained HTML file that shows a finished run in 3-D in a browser");
  a.cmd->add_option("DIR", a.dir, "run directory (scenario.yaml, trajectory.csv, summary.json)")
      ->required();
  a.cmd->add_option("--out", a.out, "the HTML file to write (default DIR/view.html)");
}

// the processes of the DDS team (started by `run --transport dds`, or by hand on other hosts)
void addAgentCommand(CLI::App& app, AgentArgs& a) {
  a.cmd = app.add_subcommand("agent", "Run one agent's NMPC as a process on DDS");
  addInteger(a.cmd, "--id", a.id, 1, kMaxAgents, "agent index (1 = the leader)")->required();
  a.cmd->add_option("SCENARIO", a.file, "scenario YAML file (default: the built-in)");
  addNumber(a.cmd, "--duration", a.duration, 0.1, 1e5, "simulated seconds");
  a.dds.solver = RunOptions{}.solver;  // the CLI's default solver (docs/solvers.md)
  a.cmd->add_option("--solver", a.dds.solver, "NLP solver")->check(solverName());
  addNumber(a.cmd, "--speed-margin", a.speed_margin, 0.0, 0.99,
            "overrides controller.speed_margin");
  addDdsOptions(a.cmd, a.dds);
  addNumber(a.cmd, "--kill-at", a.kill_at, 0.0, 1e5,
            "kill this process (SIGKILL) at the first state of this simulated time [s] (what "
            "run --kill-agent does with --pace)");
  addNumber(a.cmd, "--join-at", a.dds.join_at_s, 0.0, 1e5,
            "a restarted agent: join the running team at the first state of this simulated time "
            "[s], silent before (what run --restart-at does over dds)");
  a.cmd->add_option("--enclave", a.dds.security_enclave,
                    "with --security: the keystore's enclave (default cotrans/agent_I)");
}

void addPlantCommand(CLI::App& app, PlantArgs& a) {
  a.cmd = app.add_subcommand(
      "plant", "Run the plant as a process on DDS: publishes the measured states, writes the run");
  a.cmd->add_option("SCENARIO", a.file, "scenario YAML file (default: the built-in)");
  addNumber(a.cmd, "--duration", a.duration, 0.1, 1e5, "simulated seconds");
  a.dds.solver = RunOptions{}.solver;
  a.cmd->add_option("--solver", a.dds.solver, "the agents' NLP solver (recorded)")
      ->check(solverName());
  a.cmd->add_option("--out", a.ro.out_dir, "output directory");
  a.cmd->add_flag("--overwrite", a.ro.overwrite,
                  "--out may hold a previous run: its outputs there are removed first");
  a.cmd->add_flag("--no-plots", a.ro.no_plots, "do not make the figures");
  addNumber(a.cmd, "--speed-margin", a.speed_margin, 0.0, 0.99,
            "overrides controller.speed_margin");
  addDdsOptions(a.cmd, a.dds);
  addNumber(a.cmd, "--rejoin-at", a.dds.rejoin_at_s, 0.0, 1e5,
            "lock-step: at the first instant of this simulated time also wait for the inputs of "
            "the passive agents (a restarted agent rejoins then: run --restart-at)");
  a.cmd->add_option("--enclave", a.dds.security_enclave,
                    "with --security: the keystore's enclave (default cotrans/plant)");
}

void addBenchCommand(CLI::App& app, BenchArgs& a) {
  a.cmd = app.add_subcommand(
      "bench",
      "Run the decentralized and the centralized controller on one scenario and compare "
      "their wall times");
  a.cmd->add_option("SCENARIO", a.file, "scenario YAML file (default: the built-in paper.yaml)");
  addNumber(a.cmd, "--duration", a.duration, 0.1, 1e5,
            "simulated seconds (default: the scenario's)");
  a.cmd->add_option("--out", a.out,
                    "output directory (default: out/<scenario>-bench); must be new or empty "
                    "unless --overwrite");
  a.cmd->add_flag("--overwrite", a.overwrite, "--out may hold a previous bench.json");
  a.cmd->add_option("--solver", a.solver, "NLP solver of both controllers (default sqp-rti)")
      ->check(solverName());
  a.cmd->add_flag("--scaling", a.scaling,
                  "the scaling study (docs/scaling.md): generated teams of --sizes agents, "
                  "decentralized against centralized; writes scaling.csv, scaling.json, "
                  "scaling.png (default --out out/scaling-bench, --duration 20)");
  a.cmd
      ->add_option("--sizes", a.study.sizes, "with --scaling: team sizes (default 2,3,4,6,8,12,16)")
      ->delimiter(',');
  a.cmd
      ->add_option(
          "--controllers", a.study.controllers,
          "with --scaling: the controllers, comma-separated (default decentralized,centralized)")
      ->delimiter(',');
  a.cmd->add_flag("--no-plots", a.no_plots, "with --scaling: no scaling.png");
  a.cmd->add_flag("--quiet", a.quiet, "with --scaling: no heading line");
}

void addGenerateCommand(CLI::App& app, GenerateArgs& a) {
  a.cmd = app.add_subcommand(
      "generate", "Write a random feasible scenario (seeded; docs/generated-scenarios.md)");
  addGenerateOptions(a.cmd, a.options);
}

// the scenario file (empty: the built-in paper scenario) with --speed-margin and --duration
Scenario loadScenario(const std::string& file, double d, double margin = -1.0) {
  Scenario sc = file.empty() ? paperScenario() : loadScenarioFile(file);
  if (margin >= 0.0) {
    ScenarioSpec spec = sc.spec();
    spec.controller.speed_margin = margin;
    sc = buildScenario(spec, sc.source());
  }
  if (d > 0) {
    checkDuration("--duration", d, sc.dt());
    ScenarioSpec spec = sc.spec();
    spec.duration = d;
    sc = buildScenario(spec, sc.source());
  }
  return sc;
}

// options of the other transport are refused, not ignored; the kill fault's times are checked
void checkRunTransportOptions(RunArgs& a) {
  CLI::App* run = a.cmd;
  if (a.transport == "dds") {
    refuseOptions(run, {"--plant-dt", "--plant"},
                  "not available with --transport dds (the plant process "
                  "reads the scenario file; set it there)");
    refuseOptions(run, {"--video", "--renderer", "--quiet"}, "not available with --transport dds");
    if (a.launch.kill.agent == 0)
      refuseOptions(run, {"--kill-after", "--restart-after", "--kill-at", "--restart-at"},
                    "needs --kill-agent");
    if (a.kill_at >= 0.0) {
      // the kill fault in simulated time, with failover (docs/transport.md, "Failover")
      refuseOptions(run, {"--kill-after", "--restart-after"},
                    "not together with --kill-at (simulated times)");
      if (a.dds.stall.any())
        throw std::invalid_argument("--kill-agent: not together with --stall-agent");
      a.launch.kill.kill_at_s = a.kill_at;
      a.launch.kill.restart_at_s = a.restart_at;
      if (a.restart_at >= 0.0 && !(a.restart_at > a.kill_at))
        throw std::invalid_argument("--restart-at: a simulated time after --kill-at expected");
      a.dds.failover = true;
    } else if (a.restart_at >= 0.0) {
      throw std::invalid_argument("--restart-at: needs --kill-at");
    }
  } else {
    refuseOptions(run, ddsOnlyRunOptions(), "applies to --transport dds only");
    if (a.launch.kill.agent > 0 && a.kill_at < 0.0)
      throw std::invalid_argument("--kill-agent: in process it needs --kill-at");
    if (a.launch.kill.agent == 0)
      refuseOptions(run, {"--kill-at", "--restart-at"}, "needs --kill-agent");
    if (!a.ro.video) refuseOptions(run, {"--renderer"}, "needs --video");
  }
}

// the scenario `run` runs: the file with --duration, --speed-margin, --plant and --plant-dt
Scenario runScenarioOf(const RunArgs& a) {
  Scenario sc = loadScenario(a.file, a.duration, a.speed_margin);
  a.dds.stall.validate(sc.team().agents());  // before any output directory or process
  if (a.dds.stall.any() && a.ro.controller != "decentralized")
    throw std::invalid_argument(
        "--stall-agent: the stall fault applies to the decentralized controller's agents");
  if (!a.plant.empty()) {
    ScenarioSpec spec = sc.spec();
    spec.plant.type = a.plant;
    sc = buildScenario(spec, sc.source());
  }
  if (a.plant_dt > 0.0) {
    if (a.transport == "dds")
      throw std::invalid_argument(
          "--plant-dt: with --transport dds the plant process reads plant_dt from the "
          "scenario file; set it there");
    ScenarioSpec spec = sc.spec();
    spec.plant_dt = a.plant_dt;
    sc = buildScenario(spec, sc.source() + " with --plant-dt");
  }
  return sc;
}

// `run --transport dds`: the plant and every agent as processes
int runDdsTeam(const Scenario& sc, RunArgs& a) {
  if (!a.plant.empty())
    throw std::invalid_argument(
        "--plant: with --transport dds the plant process reads plant.type from the "
        "scenario file; set it there");
  if (a.ro.video) throw std::invalid_argument("--video is not available with --transport dds");
  if (a.ro.controller != "decentralized")
    throw std::invalid_argument("--transport dds runs the decentralized controller only");
  a.dds.solver = a.ro.solver;
  a.launch.scenario_file = a.file;
  a.launch.duration = a.duration;
  a.launch.speed_margin = a.speed_margin;
  return runTeamProcesses(sc, a.launch, a.ro, a.dds);
}

// `run` in one process, with the stall or the kill fault in simulated time
int runInProcess(const Scenario& sc, RunArgs& a) {
  a.ro.stall = a.dds.stall;
  a.ro.carry_margin = a.dds.carry_margin;
  if (a.launch.kill.agent > 0) {
    a.ro.kill.agent = a.launch.kill.agent - 1;
    a.ro.kill.at_s = a.kill_at;
    if (a.restart_at >= 0.0) a.ro.kill.restart_at_s = a.restart_at;
    a.ro.kill.validate(sc.team().agents());
    if (a.ro.controller != "decentralized")
      throw std::invalid_argument(
          "--kill-agent: the kill fault applies to the decentralized controller's agents");
    if (a.ro.stall.any())
      throw std::invalid_argument("--kill-agent: not together with --stall-agent in process");
  }
  return runScenario(sc, a.ro);
}

int runRunCommand(RunArgs& a) {
  checkRunTransportOptions(a);
  const Scenario sc = runScenarioOf(a);
  if (a.transport == "dds") return runDdsTeam(sc, a);
  return runInProcess(sc, a);
}

int runAgentSubcommand(const AgentArgs& a) {
  const Scenario sc = loadScenario(a.file, a.duration, a.speed_margin);
  if (a.id > sc.team().agents())
    throw std::invalid_argument("--id: 1.." + std::to_string(sc.team().agents()) +
                                " expected, got " + std::to_string(a.id));
  return runAgentCommand(sc, a.id - 1, a.dds, a.kill_at);
}

int runPlantSubcommand(PlantArgs& a) {
  const Scenario sc = loadScenario(a.file, a.duration, a.speed_margin);
  a.ro.solver = a.dds.solver;
  return runPlantCommand(sc, a.dds, a.ro);
}

int runCheckSubcommand(const CheckArgs& a) {
  if (*a.expand && a.options.write_scenario.empty())
    throw std::invalid_argument("--expand-robots: needs --write-scenario");
  return runCheck(a.file, a.options);
}

// `bench --scaling`: its options, and none of the one-scenario bench's
int runScalingSubcommand(const BenchArgs& a) {
  if (!a.file.empty())
    throw std::invalid_argument("--scaling generates its teams: no SCENARIO expected, got '" +
                                a.file + "'");
  ScalingOptions o = a.study;
  if (a.cmd->count("--solver") > 0) o.solver = a.solver;
  if (a.duration > 0) o.duration = a.duration;
  o.out = a.out;
  o.overwrite = a.overwrite;
  o.plots = !a.no_plots;
  o.quiet = a.quiet;
  return runScaling(o);
}

int runBenchSubcommand(const BenchArgs& a) {
  if (a.scaling) return runScalingSubcommand(a);
  for (const char* opt : {"--sizes", "--controllers", "--no-plots", "--quiet"})
    if (a.cmd->count(opt) > 0) throw std::invalid_argument(std::string(opt) + ": needs --scaling");
  Scenario sc = a.file.empty() ? paperScenario() : loadScenarioFile(a.file);
  if (a.duration > 0) {
    checkDuration("--duration", a.duration, sc.dt());
    ScenarioSpec spec = sc.spec();
    spec.duration = a.duration;
    sc = buildScenario(spec, sc.source());
  }
  return runBench(sc, a.out, a.solver, a.overwrite);
}

int printMjcf(const MjcfArgs& a) {
  const Scenario sc = paperScenario();
  std::cout << robotToMjcf(sc.team().robots[static_cast<std::size_t>(a.agent - 1)]);
  return 0;
}

// every subcommand's values, in the order the subcommands are listed in --help
struct Commands {
  CheckModelArgs check_model;
  MjcfArgs mjcf;
  CheckArgs check;
  RunArgs run;
  RenderArgs render;
  ViewArgs view;
  AgentArgs agent;
  PlantArgs plant;
  BenchArgs bench;
  GenerateArgs generate;
};

void addCommands(CLI::App& app, Commands& c) {
  app.require_subcommand(0, 1);
  addCheckModelCommand(app, c.check_model);
  addMjcfCommand(app, c.mjcf);
  addCheckCommand(app, c.check);
  addRunCommand(app, c.run);
  addRenderCommand(app, c.render);
  addViewCommand(app, c.view);
  addAgentCommand(app, c.agent);
  addPlantCommand(app, c.plant);
  addBenchCommand(app, c.bench);
  addGenerateCommand(app, c.generate);
}

// the checks of the parsed options that come before any scenario is read
void checkParsedOptions(const CLI::App& app, const Commands& c) {
  // a build without Ipopt refuses --solver ipopt, naming the option (docs/solvers.md, "Without
  // Ipopt"); the default, sqp-rti, is in every build
  if (*c.agent.cmd)
    requireSolver("--solver", c.agent.dds.solver);
  else if (*c.plant.cmd)
    requireSolver("--solver", c.plant.dds.solver);
  else if (*c.bench.cmd)
    requireSolver("--solver", c.bench.solver);
  else if (*c.run.cmd)
    requireSolver("--solver", c.run.ro.solver);
  else if (app.get_subcommands().empty())
    requireSolver("cotrans run --solver", c.run.ro.solver);
  // the stall's times and factor mean nothing without the stalled agent
  for (const auto& [cmd, st] :
       {std::pair<CLI::App*, const StallFault*>{c.run.cmd, &c.run.dds.stall},
        {c.agent.cmd, &c.agent.dds.stall},
        {c.plant.cmd, &c.plant.dds.stall}})
    if (*cmd && st->agent < 0)
      refuseOptions(cmd, {"--stall-at", "--stall-for", "--stall-factor"}, "needs --stall-agent");
  // --ros2 is the shipped configuration's interfaces and discovery: not together with others
  for (const auto& [cmd, dds] : {std::pair<CLI::App*, const DdsTeamOptions*>{c.run.cmd, &c.run.dds},
                                 {c.agent.cmd, &c.agent.dds},
                                 {c.plant.cmd, &c.plant.dds}})
    if (*cmd && dds->dds.ros2)
      refuseOptions(cmd, {"--interface", "--peer"},
                    "not with --ros2 (config/cyclonedds-ros2.xml chooses the interface and the "
                    "discovery)");
}

// runs the parsed subcommand
int dispatch(const CLI::App& app, Commands& c) {
  checkParsedOptions(app, c);
  if (*c.run.cmd) return runRunCommand(c.run);
  if (*c.agent.cmd) return runAgentSubcommand(c.agent);
  if (*c.plant.cmd) return runPlantSubcommand(c.plant);
  if (*c.check.cmd) return runCheckSubcommand(c.check);
  if (*c.generate.cmd) return runGenerate(c.generate.options);
  if (*c.render.cmd) return renderRun(c.render.dir, c.render.renderer);
  if (*c.view.cmd) return viewRun(c.view.dir, c.view.out);
  if (*c.bench.cmd) return runBenchSubcommand(c.bench);
  if (*c.mjcf.cmd) return printMjcf(c.mjcf);
  if (*c.check_model.cmd) return runModelCheck(c.check_model.options);
  // no subcommand: the main job, `cotrans run` on the built-in paper scenario
  return runScenario(paperScenario(), c.run.ro);
}

}  // namespace
}  // namespace cotrans::app

int main(int argc, char** argv) {
  CLI::App app{"cotrans: decentralized cooperative object transportation with NMPC"};
  cotrans::app::Commands commands;
  cotrans::app::addCommands(app, commands);

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int rc = app.exit(e);
    return rc == 0 ? 0 : 2;  // usage errors exit 2
  }

  try {
    return cotrans::app::dispatch(app, commands);
  } catch (const std::exception& e) {
    std::cerr << "cotrans: error: " << e.what() << "\n";
    return 2;
  }
}
