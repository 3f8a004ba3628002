#pragma once

#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

#include "cotrans/sim/scenario.hpp"

namespace cotrans::app {

/// MuJoCo's renderer cannot run here: the build has no OSMesa, or no offscreen OpenGL context
/// could be made. what() says which.
struct RendererUnavailable : std::runtime_error {
  using std::runtime_error::runtime_error;
};

/// Whether this build has MuJoCo's offscreen renderer (OSMesa found at configure time).
bool mujocoRendererBuilt();

/// What renderRunMujoco wrote: the files, and whether ffmpeg made the videos.
struct MujocoRenderOutput {
  std::vector<std::string> written;
  bool videos = false;  ///< false: ffmpeg not found, only the key frames written
};

/// `cotrans render --renderer mujoco`: the frames of a finished run drawn by MuJoCo's own
/// renderer offscreen (OSMesa; mjv_updateScene, mjr_render, mjr_readPixels) from the team's MJCF
/// (teamToMjcf) with the logged joint angles set into qpos (mj_kinematics), the link geometry
/// (rods, joints, the base's box) added to the scene, a floor and a fixed camera on the
/// workspace; one frame per 0.2 s of simulated time. Writes DIR/render/keyframe_<k>.png (the
/// same five instants as the matplotlib renderer) and, through ffmpeg, run.mp4 and run.gif.
/// Throws RendererUnavailable when no OpenGL context can be made, std::runtime_error on bad
/// inputs.
MujocoRenderOutput renderRunMujoco(const Scenario& sc, const std::filesystem::path& dir);

/// An 8-bit RGB PNG of w x h pixels (rows top-down), zlib-compressed, written atomically.
void writePng(const std::filesystem::path& path, int w, int h,
              const std::vector<unsigned char>& rgb);

}  // namespace cotrans::app
