// MuJoCo MJCF generated from a RobotModel: the one description of a robot feeds both our own
// dynamics and the independent engine (cross-checks now, the MuJoCo plant later).
//
// MuJoCo rejects moving bodies without mass, so joints whose links are massless (the x, y slides
// of a ground base, the six joints of a floating base) are merged into the next body with mass:
// MuJoCo applies several joints of one body in sequence, each about its own anchor and axis in
// the body frame, which reproduces the chain exactly when every joint's fixed transform is folded
// into the anchors and axes of the joints after it.
#pragma once

#include <string>

#include "cotrans/model/robot.hpp"

namespace cotrans {

struct MjcfOptions {
  double timestep = 1e-3;
  bool contacts = false;     ///< MuJoCo contacts (off: our volumes are only for constraints)
  bool volume_geoms = true;  ///< bounding ellipsoids as visual geoms (no mass, no contact)
  std::string prefix;        ///< prepended to every body/joint name (several agents)
};

/// The <body> tree of one robot (joints, inertials, volume geoms, an end-effector site), to be
/// placed inside <worldbody>. Throws std::invalid_argument if the chain ends in massless links.
std::string robotBodyMjcf(const RobotModel& robot, const MjcfOptions& options);

/// A complete MJCF document with one robot and a motor on each joint.
std::string robotToMjcf(const RobotModel& robot, const MjcfOptions& options = {});

}  // namespace cotrans
