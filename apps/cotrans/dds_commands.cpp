#include "dds_commands.hpp"

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <optional>
#include <stdexcept>
#include <thread>

#include <fmt/core.h>
#include <nlohmann/json.hpp>

#include "cli_values.hpp"
#include "cotrans/io/files.hpp"
#include "cotrans/io/scenario_yaml.hpp"
#include "cotrans/sim/closed_loop.hpp"
#include "cotrans/sim/mujoco_plant.hpp"

namespace cotrans::app {

namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

double secondsSince(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

void onStopSignal(int) {
  ddsStopRequested() = true;
}

std::string number(double v) {
  return fmt::format("{}", v);
}

// the options a child gets: everything that shapes the run, as on the command line
std::vector<std::string> childArgs(const DdsTeamOptions& o) {
  std::vector<std::string> a = {"--domain", std::to_string(o.dds.domain), "--solver", o.solver};
  if (o.dds.ros2) {
    a.push_back("--ros2");
  } else {
    a.insert(a.end(), {"--interface", o.dds.interface});
    for (const std::string& p : o.dds.peers) a.insert(a.end(), {"--peer", p});
  }
  if (!o.security_keystore.empty()) a.insert(a.end(), {"--security", o.security_keystore});
  if (o.lockstep) a.push_back("--lockstep");
  a.insert(a.end(), {"--agent-deadline",
                     number(o.agent_deadline_s),
                     "--max-prediction-age",
                     std::to_string(o.max_prediction_age),
                     "--timeout",
                     number(o.timeout_s),
                     "--input-timeout",
                     number(o.input_timeout_s),
                     "--lease",
                     number(o.lease_s),
                     "--deadline",
                     number(o.deadline_s),
                     "--seed",
                     std::to_string(o.faults.seed),
                     "--drop",
                     number(o.faults.drop),
                     "--delay-ms",
                     number(1e3 * o.faults.delay_s),
                     "--duplicate",
                     number(o.faults.duplicate),
                     "--reorder",
                     number(o.faults.reorder)});
  if (o.pace > 0.0) a.insert(a.end(), {"--pace", number(o.pace)});
  if (o.failover) a.insert(a.end(), {"--failover", "--carry-margin", number(o.carry_margin)});
  if (o.stall.any())
    a.insert(a.end(), {"--stall-agent", std::to_string(o.stall.agent + 1), "--stall-at",
                       number(o.stall.at_s), "--stall-for", number(o.stall.for_s), "--stall-factor",
                       number(o.stall.factor)});
  return a;
}

// fork and exec this binary with args, in process group pgid (0: a new group led by the child)
pid_t spawn(const std::vector<std::string>& args, pid_t pgid) {
  std::vector<char*> argv;
  static const std::string self = "/proc/self/exe";
  argv.push_back(const_cast<char*>("cotrans"));
  for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  std::fflush(stdout);
  std::fflush(stderr);
  const pid_t pid = fork();
  if (pid < 0) throw std::runtime_error("fork failed");
  if (pid == 0) {
    setpgid(0, pgid);
    signal(SIGINT, SIG_DFL);
    signal(SIGTERM, SIG_DFL);
    execv(self.c_str(), argv.data());
    _exit(127);
  }
  setpgid(pid, pgid == 0 ? pid : pgid);  // also here: no race with the child's own call
  return pid;
}

struct Child {
  std::string name;
  std::vector<std::string> args;
  pid_t pid = -1;
  bool running = false;
  int status = 0;
};

// reaps children that exited; true when `c` is still running
bool poll(Child& c) {
  if (!c.running) return false;
  int st = 0;
  const pid_t r = waitpid(c.pid, &st, WNOHANG);
  if (r == c.pid) {
    c.running = false;
    c.status = st;
  }
  return c.running;
}

int exitCode(int status) {
  if (WIFEXITED(status)) return WEXITSTATUS(status);
  return 128 + (WIFSIGNALED(status) ? WTERMSIG(status) : 0);
}

// SIGTERM to the group, then SIGKILL after grace_s; every child is reaped
void stopAll(std::vector<Child>& children, pid_t pgid, double grace_s) {
  if (pgid > 0) kill(-pgid, SIGTERM);
  const auto t0 = Clock::now();
  for (;;) {
    bool any = false;
    for (Child& c : children) any = poll(c) || any;
    if (!any) return;
    if (secondsSince(t0) > grace_s) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  if (pgid > 0) kill(-pgid, SIGKILL);
  for (Child& c : children)
    if (c.running) {
      int st = 0;
      waitpid(c.pid, &st, 0);  // after SIGKILL this returns at once
      c.running = false;
      c.status = st;
    }
}

}  // namespace

void addDdsOptions(CLI::App* app, DdsTeamOptions& o) {
  // every number strictly checked (cli_values.hpp): no hexadecimal, nan or trailing characters
  addInteger(app, "--domain", o.dds.domain, 0, 232, "DDS domain id (each concurrent team its own)");
  app->add_option("--interface", o.dds.interface,
                  "network interface (name or address) DDS uses (default lo)");
  app->add_option("--peer", o.dds.peers, "unicast discovery peer address (repeatable)");
  app->add_flag("--ros2", o.dds.ros2,
                "ROS 2 out of the box: the shipped config/cyclonedds-ros2.xml (default interface, "
                "multicast and same-host unicast discovery) instead of --interface and --peer");
  app->add_flag("--lockstep", o.lockstep,
                "deterministic: agents wait for the predictions of the same instant");
  addNumber(app, "--agent-deadline", o.agent_deadline_s, 1e-4, 60.0,
            "real-time: seconds agent i waits per priority level for predictions");
  addInteger(app, "--max-prediction-age", o.max_prediction_age, 0, 1000,
             "oldest prediction (instants) read shifted; older: the team holds");
  addNumber(app, "--timeout", o.timeout_s, 0.01, 1e5, "longest wait for any one message [s]");
  addNumber(app, "--input-timeout", o.input_timeout_s, 0.001, 1e5,
            "real-time: longest the plant waits for a live agent's input [s]");
  addNumber(app, "--lease", o.lease_s, 0.01, 1e3, "LIVELINESS lease of every writer [s]");
  addNumber(app, "--deadline", o.deadline_s, 0.001, 1e3, "DEADLINE period of every reader [s]");
  app->add_option("--security", o.security_keystore,
                  "DDS Security: SROS2-style keystore (scripts/make-dds-security.sh); each "
                  "process uses its enclave KEYSTORE/enclaves/cotrans/{plant,agent_I}");
  addInteger(app, "--seed", o.faults.seed, 0u, 0xffffffffu, "seed of the fault injection");
  addNumber(app, "--drop", o.faults.drop, 0.0, 1.0, "probability a prediction is dropped");
  addNumber(
      app, "--delay-ms", [&o](double ms) { o.faults.delay_s = 1e-3 * ms; }, 0.0, 1e5,
      "delay of every prediction [ms]");
  addNumber(app, "--duplicate", o.faults.duplicate, 0.0, 1.0,
            "probability a prediction is sent twice");
  addNumber(app, "--reorder", o.faults.reorder, 0.0, 1.0,
            "probability a prediction is held back behind the next one");
  addNumber(app, "--pace", o.pace, 1e-3, 1e3,
            "dds: paced plant, simulated time at this factor of wall-clock speed (1: the "
            "robot's own period); it takes what input arrived by each deadline");
  addStallOptions(app, o.stall);
  app->add_flag("--failover", o.failover,
                "dds: a dead agent (lost liveliness, or real time: predictions older than "
                "--max-prediction-age) is dropped at the next instant, the next by priority "
                "leading, its robot passive; a restarted one rejoins as the lowest-priority "
                "follower (default: the team holds until it is back)");
  addNumber(app, "--carry-margin", o.carry_margin, 0.0, 0.99,
            "failover: the live agents' holding wrenches must lie within (1 - this) of their "
            "input bounds, else the team comes to a safe stop (default 0.2)");
}

void addStallOptions(CLI::App* app, StallFault& s) {
  addInteger(
      app, "--stall-agent", [&s](int i) { s.agent = i - 1; }, 1, kMaxAgents,
      "stall this agent's computation (1-based): no input of it reaches the plant during the "
      "stall (the plant applies its kept plan, then brakes)");
  addNumber(app, "--stall-at", s.at_s, 0.0, 1e5, "simulated time the stall starts at [s]");
  addNumber(app, "--stall-for", s.for_s, 1e-6, 1e5, "simulated length of the stall [s]");
  addNumber(app, "--stall-factor", s.factor, 1.0, 1e3,
            "dds --pace: during the stall the agent's solves take this many times longer "
            "instead (its inputs miss the deadlines for real)");
}

void installStopHandlers() {
  struct sigaction sa {};
  sa.sa_handler = onStopSignal;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
}

namespace {

// o with the DDS Security files of `enclave` (or --enclave) when --security is given
DdsTeamOptions withSecurity(const DdsTeamOptions& o, const std::string& enclave) {
  DdsTeamOptions s = o;
  if (!o.security_keystore.empty())
    s.dds.security = ddsSecurityFromKeystore(
        o.security_keystore, o.security_enclave.empty() ? enclave : o.security_enclave);
  else if (!o.security_enclave.empty())
    throw std::invalid_argument("--enclave: needs --security KEYSTORE");
  return s;
}

}  // namespace

int runAgentCommand(const Scenario& sc, int id, const DdsTeamOptions& options, double kill_at_s) {
  DdsTeamOptions o = withSecurity(options, agentEnclave(id));
  o.scenario_digest = scenarioDigest(sc);
  if (kill_at_s >= 0.0)
    o.on_state = [kill_at_s](double t) {
      if (t >= kill_at_s - 1e-9) raise(SIGKILL);  // as `kill -9` from outside: no clean-up
    };
  installStopHandlers();
  return runDdsAgent(sc, id, o);
}

int runPlantCommand(const Scenario& sc, const DdsTeamOptions& options, const RunOptions& ro) {
  DdsTeamOptions o = withSecurity(options, plantEnclave());
  o.scenario_digest = scenarioDigest(sc);
  installStopHandlers();
  const fs::path dir = prepareRunDir(sc, ro);
  ClosedLoopOptions loop;
  loop.solver = o.solver;
  loop.make_plant = makeScenarioPlant;  // the scenario's plant: rk4 or MuJoCo
  const RunResult r = runDdsPlant(sc, o, loop);
  reportRun(sc, r, ro, dir);
  return runExitCode(r);
}

namespace {

// the checks of a team run before any process starts: the options, --kill-agent's range and
// every process's enclave
void checkTeamLaunch(const Scenario& sc, const TeamLaunch& launch, const DdsTeamOptions& o) {
  o.validate();
  const int N = sc.team().agents();
  if (launch.kill.agent < 0 || launch.kill.agent > N)
    throw std::invalid_argument("--kill-agent: 1.." + std::to_string(N) + " expected");
  // every process's enclave, before any process starts: a missing file exits 2 here
  if (!o.security_keystore.empty()) {
    withSecurity(o, plantEnclave());
    for (int i = 0; i < N; ++i) withSecurity(o, agentEnclave(i));
  }
}

// the arguments of every child: the scenario file, the run's overrides and the DDS options
std::vector<std::string> commonChildArgs(const TeamLaunch& launch, const DdsTeamOptions& o) {
  std::vector<std::string> common;
  if (!launch.scenario_file.empty()) common.push_back(launch.scenario_file);
  if (launch.duration > 0) common.insert(common.end(), {"--duration", number(launch.duration)});
  if (launch.speed_margin >= 0)
    common.insert(common.end(), {"--speed-margin", number(launch.speed_margin)});
  const std::vector<std::string> dds = childArgs(o);
  common.insert(common.end(), dds.begin(), dds.end());
  return common;
}

// the team as child processes in one process group: the plant (children[0]), then agents 1..N;
// the kill fault of --kill-agent injected while they run
class TeamProcesses {
 public:
  TeamProcesses(const Scenario& sc, const TeamLaunch& launch, const DdsTeamOptions& o)
      : sc_(sc), launch_(launch), o_(o) {}

  // the plant's and every agent's arguments; the victim's with its kill time, its restart's
  // kept aside
  void makeChildren(const std::vector<std::string>& common, const fs::path& dir, bool no_plots) {
    const int N = sc_.team().agents();
    Child plant{"plant", {"plant"}};
    plant.args.insert(plant.args.end(), common.begin(), common.end());
    // the directory is checked and cleaned here: the plant writes into it
    plant.args.insert(plant.args.end(), {"--out", dir.string(), "--overwrite"});
    if (no_plots) plant.args.push_back("--no-plots");
    children_.push_back(plant);
    // paced: the kill fault's times are simulated; the victim kills itself at the first state of
    // t >= --kill-after (its restart, R / pace wall seconds later, runs without that option).
    // --kill-at (failover): simulated in every mode; the victim kills itself at the first state
    // of t >= T, its restart starts at once and joins at the first state of t >= R (--join-at)
    sim_kill_ = launch_.kill.agent > 0 && launch_.kill.kill_at_s >= 0.0;
    paced_kill_ = sim_kill_ || (o_.pace > 0.0 && launch_.kill.agent > 0);
    kill_time_ = sim_kill_ ? launch_.kill.kill_at_s : launch_.kill.kill_after_s;
    if (sim_kill_ && launch_.kill.restart_at_s >= 0.0 && o_.lockstep)
      children_.front().args.insert(children_.front().args.end(),
                                    {"--rejoin-at", number(launch_.kill.restart_at_s)});
    for (int i = 1; i <= N; ++i) {
      Child a{"agent " + std::to_string(i), {"agent", "--id", std::to_string(i)}};
      a.args.insert(a.args.end(), common.begin(), common.end());
      if (paced_kill_ && i == launch_.kill.agent) {
        restart_args_ = a.args;
        if (sim_kill_ && launch_.kill.restart_at_s >= 0.0)
          restart_args_.insert(restart_args_.end(),
                               {"--join-at", number(launch_.kill.restart_at_s)});
        a.args.insert(a.args.end(), {"--kill-at", number(kill_time_)});
      }
      children_.push_back(a);
    }
    restart_wall_ = sim_kill_     ? 0.0
                    : paced_kill_ ? launch_.kill.restart_after_s / o_.pace
                                  : launch_.kill.restart_after_s;
    will_restart_ =
        sim_kill_ ? launch_.kill.restart_at_s >= 0.0 : launch_.kill.restart_after_s >= 0;
  }

  // every child started, the first one leading the process group
  void startAll() {
    installStopHandlers();
    for (Child& c : children_) {
      c.pid = spawn(c.args, pgid_);
      c.running = true;
      if (pgid_ == 0) pgid_ = c.pid;
    }
  }

  // until the plant exits, with the kill fault on the way; an exit code when the team had to be
  // stopped (130: a signal, 1: the wall-clock bound), none when the plant finished
  std::optional<int> superviseUntilThePlantEnds() {
    bound_ = launch_.run_timeout_s > 0 ? launch_.run_timeout_s : 60.0 + 20.0 * sc_.duration();
    t0_ = Clock::now();
    bool timed_out = false;
    for (;;) {
      for (Child& c : children_) poll(c);
      Child& pl = children_.front();
      if (!pl.running) break;
      if (ddsStopRequested()) {
        stopAll(children_, pgid_, 5.0);
        std::cerr << "cotrans: stopped by a signal; the team is shut down\n";
        return 130;
      }
      if (secondsSince(t0_) > bound_) {
        timed_out = true;
        break;
      }
      if (launch_.kill.agent > 0) injectKillFault();
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    if (timed_out) {
      stopAll(children_, pgid_, 5.0);
      std::cerr << "cotrans: the team did not finish within " << bound_ << " s; stopped\n";
      return 1;
    }
    return std::nullopt;
  }

  // after the plant: its exit code, or 1 when an agent failed; the agents given 10 s to leave,
  // the kill fault recorded in dir/summary.json
  int finish(const fs::path& dir) {
    const int rc = exitCode(children_.front().status);
    waitForTheAgents();
    const bool agent_failed = reportFailedAgents();
    recordKillFault(dir / "summary.json");
    if (rc == 0 && agent_failed) return 1;
    return rc;
  }

 private:
  // one look at the victim: its own SIGKILL noticed (paced), killed at the wall time (not
  // paced), restarted when its restart is due
  void injectKillFault() {
    Child& victim = children_[static_cast<std::size_t>(launch_.kill.agent)];
    if (paced_kill_ && !killed_ && !victim.running && WIFSIGNALED(victim.status) &&
        WTERMSIG(victim.status) == SIGKILL) {  // it killed itself at the simulated time
      killed_ = true;
      killed_at_ = Clock::now();
      awaiting_restart_ = true;
      ++kills_;
      std::cerr << "cotrans: killed agent " << launch_.kill.agent << " (SIGKILL) at simulated "
                << kill_time_ << " s, " << secondsSince(t0_) << " s wall\n";
    }
    if (!paced_kill_ && !killed_ && secondsSince(t0_) >= launch_.kill.kill_after_s &&
        victim.running) {
      kill(victim.pid, SIGKILL);
      waitpid(victim.pid, &victim.status, 0);
      victim.running = false;
      killed_ = true;
      killed_at_ = Clock::now();
      awaiting_restart_ = true;
      ++kills_;
      std::cerr << "cotrans: killed agent " << launch_.kill.agent << " (SIGKILL) at "
                << secondsSince(t0_) << " s\n";
    }
    if (awaiting_restart_ && will_restart_ && secondsSince(killed_at_) >= restart_wall_) {
      if (paced_kill_) victim.args = restart_args_;
      victim.pid = spawn(victim.args, pgid_);
      victim.running = true;
      awaiting_restart_ = false;
      ++restarts_;
      std::cerr << "cotrans: restarted agent " << launch_.kill.agent << " at " << secondsSince(t0_)
                << " s\n";
    }
  }

  // the agents leave once the plant said the run is over; what is left after 10 s is stopped
  void waitForTheAgents() {
    const auto end0 = Clock::now();
    for (;;) {
      bool any = false;
      for (Child& c : children_) any = poll(c) || any;
      if (!any || secondsSince(end0) > 10.0) break;
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    stopAll(children_, pgid_, 2.0);
  }

  // every agent that exited non-zero (the victim of a kill without restart excepted) reported;
  // true when there was one
  bool reportFailedAgents() const {
    bool agent_failed = false;
    for (std::size_t k = 1; k < children_.size(); ++k) {
      const int a = exitCode(children_[k].status);
      const bool victim = static_cast<int>(k) == launch_.kill.agent && killed_ && restarts_ == 0;
      if (a != 0 && !victim) {
        std::cerr << "cotrans: " << children_[k].name << " exited with " << a << "\n";
        agent_failed = true;
      }
    }
    return agent_failed;
  }

  // the injected process faults, recorded next to the transport's own counts
  void recordKillFault(const fs::path& summary) const {
    if (kills_ > 0 && fs::exists(summary)) {
      nlohmann::json j;
      std::ifstream(summary) >> j;
      j["transport"]["faults"]["agent_kills"] = kills_;
      j["transport"]["faults"]["agent_restarts"] = restarts_;
      if (sim_kill_)  // as in process: the kill fault in simulated time
        j["transport"]["failover"]["kill"] = {
            {"agent", launch_.kill.agent},
            {"at_s", launch_.kill.kill_at_s},
            {"restart_at_s", launch_.kill.restart_at_s >= 0.0
                                 ? nlohmann::json(launch_.kill.restart_at_s)
                                 : nlohmann::json(nullptr)}};
      writeFileAtomic(summary,
                      j.dump(2, ' ', false, nlohmann::json::error_handler_t::replace) + "\n");
    }
  }

  const Scenario& sc_;
  const TeamLaunch& launch_;
  const DdsTeamOptions& o_;
  std::vector<Child> children_;
  // the kill fault: in simulated time (--kill-at), paced (the victim kills itself), its time,
  // the restart's arguments, wall delay and whether there is one
  bool sim_kill_ = false, paced_kill_ = false;
  double kill_time_ = 0.0;
  std::vector<std::string> restart_args_;
  double restart_wall_ = 0.0;
  bool will_restart_ = false;
  pid_t pgid_ = 0;
  double bound_ = 0.0;
  Clock::time_point t0_{};
  int kills_ = 0, restarts_ = 0;
  bool killed_ = false;
  Clock::time_point killed_at_{};
  bool awaiting_restart_ = false;
};

}  // namespace

int runTeamProcesses(const Scenario& sc, const TeamLaunch& launch, const RunOptions& ro,
                     const DdsTeamOptions& o) {
  checkTeamLaunch(sc, launch, o);
  const fs::path dir = prepareRunDir(sc, ro);  // checked before any process starts
  const std::vector<std::string> common = commonChildArgs(launch, o);
  TeamProcesses team(sc, launch, o);
  team.makeChildren(common, dir, ro.no_plots);
  team.startAll();
  if (const std::optional<int> stopped = team.superviseUntilThePlantEnds()) return *stopped;
  return team.finish(dir);
}

}  // namespace cotrans::app
