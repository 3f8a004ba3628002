// `cotrans agent`, `cotrans plant` and `cotrans run --transport dds`: the decentralized team as
// processes on DDS (docs/transport.md).
#pragma once

#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "cotrans/sim/dds_team.hpp"
#include "cotrans/sim/scenario.hpp"
#include "run_command.hpp"

namespace cotrans::app {

/// A process fault `cotrans run --transport dds` injects: agent `agent` (1-based) killed with
/// SIGKILL `kill_after_s` wall seconds after the team started, restarted `restart_after_s` later
/// (negative: never).
struct KillFault {
  int agent = 0;  ///< 0: none
  double kill_after_s = 3.0;
  double restart_after_s = -1.0;
  /// --kill-at, --restart-at (>= 0): simulated times, with failover (every mode)
  double kill_at_s = -1.0;
  double restart_at_s = -1.0;
};

/// How the children are started: the scenario file (empty: the built-in one) and the duration
/// override they get.
struct TeamLaunch {
  std::string scenario_file;
  double duration = -1.0;
  double speed_margin = -1.0;   ///< the controller.speed_margin override (< 0: none)
  double run_timeout_s = -1.0;  ///< wall-clock bound of the whole team (<= 0: from the duration)
  KillFault kill;
};

/// Adds the DDS and fault options shared by `run`, `agent` and `plant` to `app` (the stall's
/// among them).
void addDdsOptions(CLI::App* app, DdsTeamOptions& o);
/// --stall-agent, --stall-at, --stall-for, --stall-factor into `s`.
void addStallOptions(CLI::App* app, StallFault& s);

/// Installs SIGINT/SIGTERM handlers that set ddsStopRequested().
void installStopHandlers();

/// `cotrans agent --id I`: exit 0 when the run ended, 1 when stopped by a signal (a timeout is
/// an error: exit 2 through main).
/// `kill_at_s` >= 0: the agent kills itself with SIGKILL at the first measured state of simulated
/// time t >= kill_at_s (`run --kill-agent` in paced mode: its fault times are simulated).
int runAgentCommand(const Scenario& sc, int id, const DdsTeamOptions& o, double kill_at_s = -1.0);
/// `cotrans plant`: the plant and the outputs; exit 0 converged, 1 not, 3 when an agent was
/// missing at the end (the team held).
int runPlantCommand(const Scenario& sc, const DdsTeamOptions& o, const RunOptions& ro);
/// `cotrans run --transport dds`: the plant and every agent as child processes of this one, in
/// their own process group; waits for them with a timeout, forwards SIGINT/SIGTERM, kills what
/// is left. Exit code: the plant's, or 1 when an agent failed, 2 on bad input.
int runTeamProcesses(const Scenario& sc, const TeamLaunch& launch, const RunOptions& ro,
                     const DdsTeamOptions& o);

}  // namespace cotrans::app
