#pragma once

#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "cotrans/sim/closed_loop.hpp"
#include "cotrans/sim/scenario.hpp"

namespace cotrans::app {

/// Options of `cotrans run` besides the scenario.
struct RunOptions {
  std::string controller = "decentralized";  ///< decentralized | centralized
  std::string solver = "sqp-rti";            ///< one of availableSolvers()
  std::string out_dir;                       ///< empty: out/<scenario>-<controller>
  bool no_plots = false;                     ///< skip the figures
  bool video = false;                        ///< render the run (cotrans render) at the end
  std::string renderer = "mujoco";           ///< --video's frames: mujoco | matplotlib
  /// --quiet: no progress line and no informational lines on stderr (the run's events, the
  /// outputs of a previous run removed, the stop by a signal); the summary, the list of files
  /// written, warnings and errors stay
  bool quiet = false;
  /// out_dir may hold files: a previous run's outputs there are removed before the run
  /// (prepareOutputDir). The default directory out/<scenario>-<controller> is always reused so.
  bool overwrite = false;
  /// The stall fault of an in-process run (--stall-agent; decentralized controller only).
  StallFault stall;
  /// The kill fault of an in-process run (--kill-agent with --kill-at; decentralized only).
  cotrans::KillFault kill;
  /// The failover's carry margin (--carry-margin; ClosedLoopOptions::carry_margin).
  double carry_margin = 0.2;
};

/// Exit codes of a finished run (docs/outputs.md).
inline constexpr int kExitConverged = 0;           ///< converged, every constraint held
inline constexpr int kExitNotConverged = 1;        ///< every constraint held, goal not reached
inline constexpr int kExitAgentLost = 3;           ///< DDS: an agent stayed missing
inline constexpr int kExitConstraintViolated = 4;  ///< a hard constraint was violated
/// The exit code of a finished run: 4 whenever a hard constraint was violated (whatever the
/// convergence), else 3 when an agent stayed missing, else 0 converged or 1.
int runExitCode(const RunResult& result);

/// Writes the Python script `content` as dir/name and runs it with Debian's python3 on dir;
/// returns the figures it reports (one path a line on its stdout) and adds the script to
/// `written`. Missing python or matplotlib (the script's exit 3) is reported on stderr, not an
/// error.
std::vector<std::string> runPlotScript(const std::filesystem::path& dir, const std::string& name,
                                       std::string_view content, std::vector<std::string>& written);

/// Runs the scenario in closed loop, prints the summary and writes summary.json, trajectory.csv
/// and the figures into the output directory (checked and prepared before the run). SIGINT and
/// SIGTERM stop the run at the next sampling instant: the outputs of what ran are written,
/// marked interrupted. Returns runExitCode, or 130 / 143 after SIGINT /
/// SIGTERM.
int runScenario(const Scenario& scenario, const RunOptions& options = {});

/// `cotrans render DIR`: key frames (PNG) and a video (MP4 and GIF, through ffmpeg) of a
/// finished run directory, drawn from its scenario.yaml and trajectory.csv (docs/outputs.md).
/// renderer "mujoco": MuJoCo's own renderer offscreen (renderRunMujoco); when it cannot run
/// here, says why on stderr and draws with "matplotlib" (tools/render_run.py: the bounding
/// ellipsoids in two views). Returns 0 when the frames and the videos were written.
int renderRun(const std::string& dir, const std::string& renderer = "mujoco");
/// Prints the run's summary and writes summary.json, trajectory.csv, solves.csv, the effective
/// scenario and (unless ro.no_plots) the figures into dir.
void reportRun(const Scenario& scenario, const RunResult& result, const RunOptions& ro,
               const std::filesystem::path& dir);
/// The output directory of a run: ro.out_dir, or out/<scenario>-<controller> (the scenario's
/// name is checked by validateName: the directory stays inside out/).
std::filesystem::path outputDir(const Scenario& scenario, const RunOptions& ro);
/// outputDir, made ready before the run (prepareOutputDir: created, write-probed, refused when
/// not empty unless ro.overwrite or the default directory). Throws std::invalid_argument.
std::filesystem::path prepareRunDir(const Scenario& scenario, const RunOptions& ro);

/// `cotrans bench`: the decentralized and the centralized controller on the same scenario, one
/// after the other; prints and writes (DIR/bench.json) their wall times, compute per sample and
/// the ratios. Returns 0 if both converged.
int runBench(const Scenario& scenario, const std::string& out_dir,
             const std::string& solver = "sqp-rti", bool overwrite = false);

}  // namespace cotrans::app
