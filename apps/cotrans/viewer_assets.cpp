#include "viewer_assets.hpp"

#include "three_module_js.hpp"
#include "three_orbit_controls_js.hpp"
#include "viewer_html.hpp"

namespace cotrans::app {

std::string_view viewerHtml() {
  return kViewerHtml;
}

std::string_view threeModuleJs() {
  return kThreeModuleJs;
}

std::string_view orbitControlsJs() {
  return kOrbitControlsJs;
}

}  // namespace cotrans::app
