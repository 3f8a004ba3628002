#pragma once

#include <string>

namespace cotrans::app {

/// `cotrans view DIR [--out FILE]`: one self-contained HTML file (default DIR/view.html) that
/// shows the finished run in DIR in 3-D in a browser (three.js inlined, no network needed): the
/// robots from their link geometry, the object, the obstacles, the bounding ellipsoids on a
/// toggle, each agent's planned horizon (plans.csv, when the run wrote one), a time slider, play
/// and pause (docs/outputs.md, "cotrans view"). Reads scenario.yaml, trajectory.csv and
/// summary.json as `cotrans render` does; a bad input throws naming the file (and the line).
/// Returns 0 when the file was written.
int viewRun(const std::string& dir, const std::string& out);

}  // namespace cotrans::app
