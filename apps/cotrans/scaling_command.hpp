// `cotrans bench --scaling`: the scaling study of issue 20 (docs/scaling.md). Generated teams of
// N agents (scalingScenario) run decentralized and centralized on the same solver, one after the
// other in this process; per run: the per-agent solve cost (ms and model evaluations), the team's
// compute per sample, the predictions and their bytes per sample, the plant's share, convergence
// and the constraint margins. Writes scaling.csv, scaling.json, plot_scaling.py and scaling.png.
#pragma once

#include <string>
#include <vector>

namespace cotrans::app {

struct ScalingOptions {
  std::vector<int> sizes = {2, 3, 4, 6, 8, 12, 16};
  std::vector<std::string> controllers = {"decentralized", "centralized"};
  std::string solver = "sqp-rti";
  double duration = 20.0;  ///< simulated seconds per run
  std::string out;         ///< default out/scaling-bench
  bool overwrite = false;
  bool plots = true;
  bool quiet = false;
};

/// Checks the options (std::invalid_argument naming the option: exit 2), runs the study, writes
/// its files; returns 0 when every run converged with every constraint held, 1 when one did not
/// converge, 4 when one violated a hard constraint.
int runScaling(const ScalingOptions& options);

}  // namespace cotrans::app
