#include "run_command.hpp"

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>
#include <algorithm>
#include <array>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iostream>
#include <limits>
#include <stdexcept>
#include <vector>

#include <fmt/core.h>
#include <nlohmann/json.hpp>

#include "cotrans/io/files.hpp"
#include "cotrans/io/results.hpp"
#include "cotrans/io/scenario_yaml.hpp"
#include "cotrans/model/constraints.hpp"
#include "cotrans/sim/closed_loop.hpp"
#include "cotrans/sim/mujoco_plant.hpp"
#include "mujoco_render.hpp"
#include "plot_run_script.hpp"
#include "progress_line.hpp"
#include "render_run_script.hpp"
#include "trajectory_csv.hpp"

namespace cotrans::app {

namespace {

namespace fs = std::filesystem;

constexpr const char* kPython = "/usr/bin/python3";

// the signal that asked an in-process run to stop (0: none)
volatile std::sig_atomic_t g_stop_signal = 0;

void onStopSignal(int sig) {
  g_stop_signal = sig;
}

// SIGINT and SIGTERM set g_stop_signal while it lives (once: the next one is the default
// action, SA_RESETHAND); the previous handlers come back after
class StopSignals {
 public:
  StopSignals() {
    g_stop_signal = 0;
    struct sigaction sa {};
    sa.sa_handler = onStopSignal;
    sigemptyset(&sa.sa_mask);
    sa.sa_flags = SA_RESETHAND | SA_RESTART;
    sigaction(SIGINT, &sa, &old_int_);
    sigaction(SIGTERM, &sa, &old_term_);
  }
  StopSignals(const StopSignals&) = delete;
  StopSignals& operator=(const StopSignals&) = delete;
  ~StopSignals() {
    sigaction(SIGINT, &old_int_, nullptr);
    sigaction(SIGTERM, &old_term_, nullptr);
  }

 private:
  struct sigaction old_int_ {};
  struct sigaction old_term_ {};
};

std::string signalName(int sig) {
  if (sig == SIGINT) return "SIGINT";
  if (sig == SIGTERM) return "SIGTERM";
  return "signal " + std::to_string(sig);
}

std::string convergedText(const RunResult& r) {
  if (r.converged) return fmt::format("converged at {:.1f} s", r.time_to_converge_s);
  return r.interrupted ? "not converged (interrupted)" : "not converged";
}
constexpr int kNoMatplotlib = 3;  // exit code of plot_run.py when matplotlib cannot be imported

std::string shellQuote(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

}  // namespace

std::vector<std::string> runPlotScript(const fs::path& dir, const std::string& name,
                                       std::string_view content,
                                       std::vector<std::string>& written) {
  const fs::path script = dir / name;
  writeFileAtomic(script, content);
  written.push_back(script.string());
  std::vector<std::string> figures;
  if (!fs::exists(kPython)) {
    std::cerr << "cotrans: " << kPython << " not found; figures skipped (run " << script.string()
              << " with a Python that has matplotlib)\n";
    return figures;
  }
  const std::string cmd =
      std::string(kPython) + " " + shellQuote(script.string()) + " " + shellQuote(dir.string());
  std::fflush(stdout);
  FILE* p = popen(cmd.c_str(), "r");
  if (!p) {
    std::cerr << "cotrans: could not start " << kPython << "; figures skipped\n";
    return figures;
  }
  std::array<char, 4096> buf{};
  std::string out;
  while (std::fgets(buf.data(), static_cast<int>(buf.size()), p)) out += buf.data();
  const int status = pclose(p);
  std::size_t start = 0;
  while (start < out.size()) {
    const std::size_t end = std::min(out.find('\n', start), out.size());
    if (end > start) figures.push_back(out.substr(start, end - start));
    start = end + 1;
  }
  const int rc = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  if (rc == kNoMatplotlib)
    std::cerr << "cotrans: matplotlib is not available to " << kPython
              << " (apt-get install python3-matplotlib); figures skipped\n";
  else if (rc != 0)
    std::cerr << "cotrans: " << name << " failed (exit " << rc << "); figures may be missing\n";
  return figures;
}

namespace {

// writes plot_run.py into dir and runs it (runPlotScript)
std::vector<std::string> makeFigures(const fs::path& dir, std::vector<std::string>& written) {
  return runPlotScript(dir, "plot_run.py", kPlotRunScript, written);
}

void printConstraints(const ConstraintReport& c) {
  if (c.allHeld()) {
    fmt::print("every hard constraint held: {} plant states, {} sampling intervals checked\n",
               c.states_checked, c.intervals_checked);
    return;
  }
  fmt::print("HARD CONSTRAINTS VIOLATED ({} of them; {} plant states checked):\n",
             c.violations.size(), c.states_checked);
  for (const ConstraintViolation& v : c.violations) {
    std::string who = v.agent == 0 ? std::string("object") : fmt::format("agent {}", v.agent);
    if (v.kind == ConstraintKind::kObstacleClearance) who += fmt::format(", obstacle {}", v.other);
    if (v.kind == ConstraintKind::kAgentClearance) who += fmt::format(" and agent {}", v.other);
    if (v.index >= 0)
      who += fmt::format(", {} {}",
                         v.kind == ConstraintKind::kInput || v.kind == ConstraintKind::kInputRate
                             ? "task row"
                             : "joint",
                         v.index + 1);
    fmt::print(
        "  {} ({}): worst {:.6g} at t = {:.2f} s against the {} bound {:.6g}; {} {} from "
        "{:.2f} s to {:.2f} s\n",
        constraintName(v.kind), who, v.worst, v.worst_t, v.upper ? "upper" : "lower", v.bound,
        v.count,
        v.kind == ConstraintKind::kInput || v.kind == ConstraintKind::kInputRate
            ? "sampling intervals"
            : "plant states",
        v.first_t, v.last_t);
  }
}

// the run's outcome: the object's final pose, convergence, the margins and clearances
void printOutcome(const Scenario& sc, const RunResult& r) {
  const TrajectorySample& last = r.samples.back();
  fmt::print(
      "scenario {}  controller {}  solver {}  plant {}  steps {}  sim {:.1f} s  wall {:.2f} s\n",
      sc.name(), r.controller, r.solver, r.plant, r.steps, r.sim_time_s, r.wall_time_s);
  std::string xo;
  for (Eigen::Index c = 0; c < last.x_O.size(); ++c)
    xo += fmt::format("{}{:.4f}", c == 0 ? "" : " ", last.x_O(c));
  fmt::print("final x_O = [{}]  |x_O - x_des| = {:.3e}\n", xo,
             last.e[0].head(last.x_O.size()).norm());
  // a value with nothing to measure is "n/a (why)", never its sentinel
  const MeasuredExtrema me = measuredExtrema(sc, r);
  auto val = [](bool has, double v, const char* why, int digits = 4) {
    return has ? fmt::format("{:.{}f}", v, digits) : fmt::format("n/a ({})", why);
  };
  fmt::print(
      "{}; min obstacle sigma {}; min agent sigma {}; min singularity margin {}; min arm-speed "
      "margin {}; max |u| {:.3f}; max c(x_O) {}; grasp {:.2e}\n",
      convergedText(r), val(me.obstacle, r.min_obstacle_separation, "no obstacle"),
      val(me.agent_pair, r.min_agent_separation, "no agent pair"),
      val(me.any, r.min_singularity_margin, "no sample"),
      val(me.arm_speed, r.min_arm_speed_margin, "no arm-speed bound"), r.max_abs_input,
      val(me.obstacle, r.max_obstacle_function, "no obstacle"), r.max_grasp_inconsistency);
  if (me.torque || me.torque_rate)
    fmt::print("min torque margin {}; min torque-rate margin {}\n",
               val(me.torque, r.min_torque_margin, "no torque bound"),
               val(me.torque_rate, r.min_torque_rate_margin, "no torque-rate bound"));
  fmt::print("min obstacle clearance {}; min inter-agent clearance {}\n",
             me.obstacle ? fmt::format("{:.4f} m", r.min_obstacle_clearance_m)
                         : std::string("n/a (no obstacle)"),
             me.agent_pair ? fmt::format("{:.4f} m", r.min_inter_agent_clearance_m)
                           : std::string("n/a (no agent pair)"));
  if (r.interrupted)
    fmt::print("interrupted by {} after {} sampling instants ({:.1f} s simulated)\n",
               r.interrupted_by.empty() ? std::string("a stop request") : r.interrupted_by, r.steps,
               r.sim_time_s);
  if (r.has_welds)
    fmt::print("max weld violation {:.3e} m, {:.3e} rad\n", r.max_weld_position_m,
               r.max_weld_angle_rad);
}

// each agent's (or the centralized controller's) solves
void printAgents(const RunResult& r) {
  for (std::size_t i = 0; i < r.agents.size(); ++i) {
    const AgentRunStats& a = r.agents[i];
    // the preparation prefetched in the background is not part of the solve time: shown apart
    std::vector<double> prefetch;
    for (double v : a.prefetch_ms)
      if (v > 0.0) prefetch.push_back(v);
    // the machine-independent cost (sim/cost_unit.hpp)
    const std::string evals =
        a.model_evaluation_s > 0.0
            ? fmt::format(" = {:.0f} model evaluations of {:.2f} us",
                          1e-3 * percentile(a.solve_ms, 0.5) / a.model_evaluation_s,
                          1e6 * a.model_evaluation_s)
            : std::string();
    fmt::print(
        "{} {} ({}): solve ms p50 {:.2f}{} p99 {:.2f} max {:.2f}{}; failures {} infeasible {} "
        "fallbacks {} (brakes {}, recoveries {}); tracking residual {:.2e}, leader plans it could "
        "not follow {}\n",
        r.controller == "centralized" ? "controller" : "agent", i + 1, a.role,
        percentile(a.solve_ms, 0.5), evals, percentile(a.solve_ms, 0.99),
        percentile(a.solve_ms, 1.0),
        prefetch.empty() ? std::string()
                         : fmt::format(" (+ prefetched in the background: p50 {:.2f} ms)",
                                       percentile(prefetch, 0.5)),
        a.failures, a.infeasible, a.fallbacks, a.brakes, a.recoveries, a.max_tracking_residual,
        a.infeasible_leader_plans);
  }
}

// the transport of a run over DDS: the faults, what was received, the holds, the QoS
void printTransport(const TransportStats& t) {
  fmt::print(
      "transport {} ({}, domain {}): predictions sent {}, dropped {}, delayed {}, duplicated "
      "{}, reordered {}; ignored {} duplicates, {} out of order; read shifted {}, missing {}; "
      "agent holds {}, team held at {} instants, plant brakes {}; liveliness lost {}, "
      "deadlines missed {}\n",
      t.transport, t.mode, t.domain, t.predictions_sent, t.dropped, t.delayed, t.duplicated,
      t.reordered, t.duplicates_ignored, t.out_of_order_ignored, t.stale_predictions,
      t.missing_predictions, t.agent_holds, t.team_hold_samples, t.plant_brakes, t.liveliness_lost,
      t.deadlines_missed);
  for (int a : t.lost_agents) fmt::print("agent {} sent no input at the last instant\n", a);
}

// the stall and kill faults, the failovers, the safe stop and the late inputs
void printFaults(const TransportStats& t) {
  if (t.stall.any())
    fmt::print("stall of agent {} at {:g} s for {:g} s (factor {:g}): {} instants stalled\n",
               t.stall.agent + 1, t.stall.at_s, t.stall.for_s, t.stall.factor, t.stalled_instants);
  if (t.kill.any())
    fmt::print(
        "kill of agent {} at {:g} s{}: {} failovers{}, {} rejoins, epoch {}; passive "
        "robot-instants {}\n",
        t.kill.agent + 1, t.kill.at_s,
        t.kill.restarts() ? fmt::format(", restart at {:g} s", t.kill.restart_at_s) : "",
        t.failovers,
        t.failover_times_s.empty() ? "" : fmt::format(" (at {:g} s)", t.failover_times_s[0]),
        t.rejoins, t.epoch, t.passive_instants);
  else if (t.failovers > 0 || t.rejoins > 0)  // over DDS the plant knows no kill fault
    fmt::print("failover: {} failovers{}, {} rejoins, epoch {}; passive robot-instants {}\n",
               t.failovers,
               t.failover_times_s.empty() ? "" : fmt::format(" (at {:g} s)", t.failover_times_s[0]),
               t.rejoins, t.epoch, t.passive_instants);
  for (const auto& [at, what] : t.configurations)
    if (at > 0.0) fmt::print("  team configuration at {:g} s: {}\n", at, what);
  if (t.safe_stop) fmt::print("safe stop at {:g} s: {}\n", t.safe_stop_time_s, t.safe_stop_reason);
  if (t.stall.any() || t.pace > 0.0 || t.plan_keeper_inputs > 0 || t.plant_stops > 0 ||
      t.input_deadlines_missed > 0)
    fmt::print(
        "inputs: deadlines missed {}, late {}; the plant applied kept plans {} times (refused "
        "{}: not brakeable from their end), stopped robots {} times, braked {} times{}\n",
        t.input_deadlines_missed, t.late_inputs, t.plan_keeper_inputs, t.kept_plans_refused,
        t.plant_stops, t.plant_brakes,
        t.pace > 0.0 ? fmt::format(" (paced at {:g}x wall-clock speed; the plant overran {} "
                                   "periods)",
                                   t.pace, t.plant_overruns)
                     : "");
}

// writes the run's files and figures into dir: `written` lists those written, `failed` those
// that could not be
void writeRunFiles(const Scenario& sc, const RunResult& r, const RunOptions& ro,
                   const fs::path& dir, std::vector<std::string>& written,
                   std::vector<std::string>& failed) {
  // each file atomically (a temporary file, then renamed); one that fails does not keep the
  // others from being written, and the failure is an error at the end
  auto writeOut = [&](const fs::path& path, const std::function<void(const fs::path&)>& w) {
    try {
      w(path);
      written.push_back(path.string());
    } catch (const std::exception& e) {
      std::cerr << "cotrans: " << e.what() << "\n";
      failed.push_back(path.string());
    }
  };
  writeOut(dir / "summary.json", [&](const fs::path& p) { writeSummaryJson(sc, r, p); });
  writeOut(dir / "trajectory.csv", [&](const fs::path& p) { writeTrajectoryCsv(sc, r, p); });
  writeOut(dir / "solves.csv", [&](const fs::path& p) { writeSolvesCsv(sc, r, p); });
  if (!r.plans.empty())  // in process: every agent's plan at every instant (cotrans view)
    writeOut(dir / "plans.csv", [&](const fs::path& p) { writePlansCsv(sc, r, p); });
  if (!sc.spec().name.empty())  // the effective scenario: every default filled in
    writeOut(dir / "scenario.yaml",
             [&](const fs::path& p) { writeFileAtomic(p, scenarioToYaml(sc)); });
  if (!ro.no_plots && failed.empty()) {
    try {
      const std::vector<std::string> figures = makeFigures(dir, written);
      written.insert(written.end(), figures.begin(), figures.end());
    } catch (const std::exception& e) {
      std::cerr << "cotrans: " << e.what() << "; figures skipped\n";
    }
  }
}

}  // namespace

void reportRun(const Scenario& sc, const RunResult& r, const RunOptions& ro,
               const std::filesystem::path& dir) {
  printOutcome(sc, r);
  printAgents(r);
  if (r.plant_failed) fmt::print("plant failed: {}\n", r.plant_error);
  printConstraints(r.constraints);
  if (r.transport.transport != "in-process") printTransport(r.transport);
  printFaults(r.transport);

  std::vector<std::string> written, failed;
  writeRunFiles(sc, r, ro, dir, written, failed);
  fmt::print("output directory {}\n", dir.string());
  for (const std::string& f : written) fmt::print("  wrote {}\n", f);
  std::fflush(stdout);
  if (!failed.empty()) {
    std::string list;
    for (const std::string& f : failed) list += (list.empty() ? "" : ", ") + f;
    throw std::runtime_error("could not write " + list);
  }
}

std::filesystem::path outputDir(const Scenario& sc, const RunOptions& ro) {
  if (!ro.out_dir.empty()) return fs::path(ro.out_dir);
  // the name becomes a directory name: no separator, no "..", no control character
  validateName(sc.name(), "scenario name");
  validateName(ro.controller, "controller");
  return fs::path("out") / (sc.name() + "-" + ro.controller);
}

std::filesystem::path prepareRunDir(const Scenario& sc, const RunOptions& ro) {
  const fs::path dir = outputDir(sc, ro);
  // the default directory belongs to cotrans: a previous run's outputs there are replaced
  const bool is_default = ro.out_dir.empty();
  const std::vector<fs::path> removed =
      prepareOutputDir(dir, ro.overwrite || is_default, is_default ? "output directory" : "--out");
  if (!removed.empty() && !ro.quiet)
    std::cerr << "cotrans: removed " << removed.size() << " output(s) of a previous run from "
              << dir.string() << "\n";
  return dir;
}

int runScenario(const Scenario& sc, const RunOptions& ro) {
  const std::vector<std::string> solvers = availableSolvers();
  if (std::find(solvers.begin(), solvers.end(), ro.solver) == solvers.end())
    throw std::invalid_argument("unknown solver '" + ro.solver + "'");
  ControllerKind kind;
  if (ro.controller == "decentralized")
    kind = ControllerKind::kDecentralized;
  else if (ro.controller == "centralized")
    kind = ControllerKind::kCentralized;
  else
    throw std::invalid_argument("unknown controller '" + ro.controller + "'");
  // before the run: a bad, unwritable or occupied directory fails now, not after it
  const fs::path dir = prepareRunDir(sc, ro);

  ClosedLoopOptions opt;
  opt.solver = ro.solver;
  opt.make_plant = makeScenarioPlant;
  opt.stall = ro.stall;
  opt.kill = ro.kill;
  opt.carry_margin = ro.carry_margin;
  // on a terminal, one line of progress (not with --quiet); the events are printed above it
  ProgressLine progress(!ro.quiet && isatty(fileno(stderr)) != 0);
  opt.on_event = [&progress, quiet = ro.quiet](const std::string& line) {
    if (quiet) return;
    progress.clear();
    std::fprintf(stderr, "cotrans: %s\n", line.c_str());
  };
  // SIGINT / SIGTERM: the loop stops at the next sampling instant and what ran is written; a
  // second signal ends the process at once (SA_RESETHAND)
  const StopSignals stop_signals;
  opt.stop = [] { return g_stop_signal != 0; };
  if (progress.enabled())
    opt.on_progress = [&progress](const RunProgress& p) { progress.update(p); };
  RunResult r = runClosedLoop(sc, kind, opt);
  progress.finish();
  const int sig = g_stop_signal;
  if (r.interrupted) {
    r.interrupted_by = signalName(sig);
    if (!ro.quiet)
      std::cerr << "cotrans: stopped by " << r.interrupted_by
                << "; writing the outputs of the run so far\n";
  }
  reportRun(sc, r, ro, dir);
  if (sig != 0) return 128 + sig;
  if (ro.video && renderRun(dir.string(), ro.renderer) != 0)
    std::cerr << "cotrans: the video of the run could not be made\n";
  return runExitCode(r);
}

int runExitCode(const RunResult& r) {
  if (!r.constraints.allHeld()) return kExitConstraintViolated;
  if (!r.transport.lost_agents.empty()) return kExitAgentLost;
  return r.converged ? kExitConverged : kExitNotConverged;
}

namespace {

// one body's world ellipsoid (centre c, shape S) at frame f, time t: a row of render_frames.csv
void putEllipsoid(std::ostream& out, int f, double t, int kind, int agent, const Eigen::Vector3d& c,
                  const Eigen::Matrix3d& S) {
  out << f << ',' << t << ',' << kind << ',' << agent;
  for (int k = 0; k < 3; ++k) out << ',' << c(k);
  out << ',' << S(0, 0) << ',' << S(0, 1) << ',' << S(0, 2) << ',' << S(1, 1) << ',' << S(1, 2)
      << ',' << S(2, 2) << '\n';
}

// one frame: the volumes of every agent at the joint angles of the sample row v (qcol: the
// columns of each agent's q), the object's volume where the leader holds it, the obstacles
void putFrame(std::ostream& out, const Scenario& sc, std::vector<RobotData>& rd,
              const std::vector<std::vector<std::size_t>>& qcol, const std::vector<double>& v,
              int frame, double t) {
  const TeamModel& team = sc.team();
  const int N = team.agents();
  for (int i = 0; i < N; ++i) {
    const auto ui = static_cast<std::size_t>(i);
    const RobotModel& r = team.robots[ui];
    VecJ<double> q(r.nq());
    for (int k = 0; k < r.nq(); ++k) q(k) = v[qcol[ui][static_cast<std::size_t>(k)]];
    forwardKinematics(r, rd[ui], q);
    std::array<WorldEllipsoid<double>, kMaxVolumes> vols;
    const int nv = agentVolumes(r, rd[ui], vols);
    for (int k = 0; k < nv; ++k)
      putEllipsoid(out, frame, t, 0, i + 1, vols[static_cast<std::size_t>(k)].c,
                   vols[static_cast<std::size_t>(k)].Sigma);
    if (i == 0) {
      const Eigen::Vector3d p_O = rd[0].p_E + rd[0].R_E * team.grasps[0].p_EO;
      const Eigen::Matrix3d R_O = rd[0].R_E * team.grasps[0].R_EO;
      const WorldEllipsoid<double> ov = objectVolume<double>(team.object, p_O, R_O);
      putEllipsoid(out, frame, t, 1, 0, ov.c, ov.Sigma);
    }
  }
  for (const Ellipsoid& o : sc.obstacles()) putEllipsoid(out, frame, t, 2, 0, o.center, o.shape());
}

// reads the run's trajectory.csv (every row checked) and writes dir/render_frames.csv: the
// world ellipsoids of every body at every frame (one frame per 0.2 s of simulated time), for
// render_run.py to project: kind 0 agent volume, 1 object volume, 2 obstacle
void writeRenderFrames(const Scenario& sc, const fs::path& dir) {
  NumericCsv traj(dir / "trajectory.csv", kMaxTrajectoryCsvBytes, "trajectory file");
  const std::size_t tcol = traj.column("t");
  const std::vector<std::vector<std::size_t>> qcol = jointColumns(sc.team(), traj);
  const fs::path frames = dir / "render_frames.csv";
  AtomicFile frames_file(frames);
  std::ostream& out = frames_file.stream();
  out << "frame,t,kind,agent,cx,cy,cz,s00,s01,s02,s11,s12,s22\n";
  std::vector<RobotData> rd;
  for (const RobotModel& r : sc.team().robots) rd.emplace_back(r);
  const double frame_dt = 0.2;
  int frame = 0;
  double next_t = 0.0;
  std::vector<double> v;
  while (traj.next(v, tcol)) {
    const double t = v[tcol];
    if (t + 1e-9 < next_t) continue;
    next_t = t + frame_dt;
    putFrame(out, sc, rd, qcol, v, frame, t);
    ++frame;
  }
  if (frame == 0) throw std::runtime_error(traj.path().string() + ": no sample rows");
  frames_file.commit();
}

// writes render_run.py into dir and runs it on dir; 0 when it rendered the frames, else 1
int runRenderScript(const fs::path& dir) {
  const fs::path script = dir / "render_run.py";
  writeFileAtomic(script, kRenderRunScript);
  if (!fs::exists(kPython)) {
    std::cerr << "cotrans: " << kPython << " not found; no frames rendered\n";
    return 1;
  }
  const std::string cmd =
      std::string(kPython) + " " + shellQuote(script.string()) + " " + shellQuote(dir.string());
  std::fflush(stdout);
  const int status = std::system(cmd.c_str());
  const int rc = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  if (rc != 0) std::cerr << "cotrans: render_run.py failed (exit " << rc << ")\n";
  return rc == 0 ? 0 : 1;
}

}  // namespace

int renderRun(const std::string& dir_name, const std::string& renderer) {
  const fs::path dir(dir_name);
  if (!fs::is_directory(dir))
    throw std::invalid_argument("render: '" + dir_name + "' is not a run directory");
  if (renderer != "mujoco" && renderer != "matplotlib")
    throw std::invalid_argument("render: unknown renderer '" + renderer + "'");
  const Scenario sc = loadScenarioFile((dir / "scenario.yaml").string());
  if (renderer == "mujoco") {
    try {
      const MujocoRenderOutput out = renderRunMujoco(sc, dir);
      for (const std::string& f : out.written) fmt::print("{}\n", f);
      std::fflush(stdout);
      if (out.videos) return 0;
      std::cerr
          << "cotrans: ffmpeg not found (apt-get install ffmpeg); key frames only, no video\n";
      return 1;
    } catch (const RendererUnavailable& e) {
      std::cerr << "cotrans: MuJoCo's renderer is not available here (" << e.what()
                << "); drawing the frames with matplotlib instead (--renderer matplotlib)\n";
    }
  }
  writeRenderFrames(sc, dir);
  return runRenderScript(dir);
}

namespace {

// per sampling instant: the decentralized agents solve one after another (priority order), so
// the compute time of an instant is the sum of their solve times; the centralized one solve
std::vector<double> perSampleCompute(const RunResult& r) {
  std::vector<double> c;
  for (const AgentRunStats& a : r.agents) {
    if (c.size() < a.solve_ms.size()) c.resize(a.solve_ms.size(), 0.0);
    for (std::size_t k = 0; k < a.solve_ms.size(); ++k) c[k] += a.solve_ms[k];
  }
  return c;
}

}  // namespace

int runBench(const Scenario& sc, const std::string& out_dir, const std::string& solver,
             bool overwrite) {
  RunOptions ro;
  ro.out_dir = out_dir;
  ro.controller = "bench";
  ro.overwrite = overwrite;
  const fs::path dir = prepareRunDir(sc, ro);  // out/<scenario>-bench by default
  nlohmann::json j;
  j["scenario"] = sc.name();
  j["sim_time_s"] = sc.duration();
  j["solver"] = solver;
  j["note"] =
      "both controllers run one after the other in this process on the same scenario, plant "
      "and solver settings; compute per sample = sum of the agents' solve times (decentralized, "
      "the agents solve in priority order) or the one solve (centralized)";
  double wall[2] = {0, 0}, med[2] = {0, 0};
  bool all_ok = true;
  for (int c = 0; c < 2; ++c) {
    const ControllerKind kind =
        c == 0 ? ControllerKind::kDecentralized : ControllerKind::kCentralized;
    ClosedLoopOptions opt;
    opt.solver = solver;
    opt.make_plant = makeScenarioPlant;
    const RunResult r = runClosedLoop(sc, kind, opt);
    const std::vector<double> per = perSampleCompute(r);
    wall[c] = r.wall_time_s;
    med[c] = percentile(per, 0.5);
    nlohmann::json e;
    e["wall_time_s"] = r.wall_time_s;
    e["compute_per_sample_ms"] = {
        {"p50", med[c]}, {"p99", percentile(per, 0.99)}, {"max", percentile(per, 1.0)}};
    nlohmann::json agents = nlohmann::json::array();
    for (const AgentRunStats& a : r.agents)
      agents.push_back({{"role", a.role}, {"solve_time_ms_p50", percentile(a.solve_ms, 0.5)}});
    e["solvers"] = agents;
    e["converged"] = r.converged;
    e["time_to_converge_s"] = r.converged ? nlohmann::json(r.time_to_converge_s) : nlohmann::json();
    e["fallbacks"] = [&] {
      int f = 0;
      for (const AgentRunStats& a : r.agents) f += a.fallbacks;
      return f;
    }();
    e["constraints_all_held"] = r.constraints.allHeld();
    j[r.controller] = e;
    all_ok = all_ok && r.converged && r.constraints.allHeld();
    fmt::print("{:<14} wall {:8.2f} s  compute per sample p50 {:7.1f} ms  {}\n", r.controller,
               r.wall_time_s, med[c], convergedText(r));
  }
  j["wall_time_ratio_centralized_over_decentralized"] = wall[1] / wall[0];
  j["compute_p50_ratio_centralized_over_decentralized"] = med[1] / med[0];
  fmt::print(
      "ratio centralized / decentralized: wall {:.2f}, compute per sample (p50) {:.2f} "
      "(the paper: 45547 s / 13450 s = 3.39)\n",
      wall[1] / wall[0], med[1] / med[0]);
  writeFileAtomic(dir / "bench.json",
                  j.dump(2, ' ', false, nlohmann::json::error_handler_t::replace) + "\n");
  fmt::print("wrote {}\n", (dir / "bench.json").string());
  return all_ok ? 0 : 1;
}

}  // namespace cotrans::app
