// The files `cotrans view` writes into its page, embedded in the binary at build time: the
// viewer's template (tools/viewer/viewer.html) and three.js with its OrbitControls from
// tools/viewer/node_modules (scripts/install-deps.sh; empty when the build found none).
#pragma once

#include <string_view>

namespace cotrans::app {

std::string_view viewerHtml();
std::string_view threeModuleJs();
std::string_view orbitControlsJs();

}  // namespace cotrans::app
