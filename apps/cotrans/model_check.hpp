// `cotrans check-model`: the foundation's checks on the built-in paper example, printed for a
// human. Until the controllers exist this is what `cotrans` runs with no arguments.
#pragma once

namespace cotrans::app {

struct ModelCheckOptions {
  int mujoco_states = 100;
  double energy_seconds = 10.0;
};

/// Prints each check with its measured figure; returns 0 when all pass, 1 otherwise.
int runModelCheck(const ModelCheckOptions& options);

}  // namespace cotrans::app
