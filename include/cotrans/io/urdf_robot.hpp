// Robots from URDF (issue 19): a URDF model's kinematic path from a root link to an end-effector
// link as a RobotModel, the serial chain the scenario's `type: chain` describes
// (docs/scenario-format.md, "robot with type: urdf"). The URDF is read by Debian's urdfdom.
#pragma once

#include <map>
#include <string>
#include <vector>

#include "cotrans/model/robot.hpp"

namespace cotrans {

/// What a scenario adds to a URDF file.
struct UrdfRobotOptions {
  std::string root_link;  ///< the chain starts here, fixed to the world; empty: the URDF's root
  std::string ee_link;    ///< the link that holds the end effector (required)
  Pose base;              ///< the root link's frame in the world (where the robot stands)
  Pose ee;                ///< the end-effector frame E in ee_link's frame
  /// Bounding ellipsoids (link frame) that replace a link's collision primitives; a link with a
  /// mesh collision must have an entry here.
  std::map<std::string, std::vector<Ellipsoid>> volumes;
  /// Joints whose URDF position limits are dropped: URDF requires a <limit> on every revolute
  /// and prismatic joint, where a mobile base's x and y have none. Each must be on the chain.
  std::vector<std::string> unbounded;
};

/// The serial chain from options.root_link to options.ee_link of the URDF text, `source` naming
/// it in messages. Each joint on the path is one joint of the chain (revolute, continuous as an
/// unlimited revolute, prismatic); `planar` becomes x, y (prismatic) and yaw (revolute) and
/// `floating` x, y, z (prismatic) and x-y-z Euler angles (revolute), in the joint's frame; fixed
/// joints are folded into the next joint's origin (or the end-effector frame), and the mass
/// of each link below a fixed joint (on or off the path) is lumped into the link it hangs from,
/// its inertia moved by the parallel-axis theorem. A link's collision spheres, boxes and
/// cylinders become their smallest enclosing ellipsoids of the same axes (radius r; box half
/// sizes times sqrt 3; a cylinder's radius times sqrt 3/2 and half length times sqrt 3).
/// Limits: lower and upper of revolute and prismatic joints, velocity (0 or absent: none).
/// Throws ScenarioError naming `source` and the link or joint at fault: XML or URDF syntax
/// (urdfdom's own message), an unknown or unreachable link, a movable joint off the path that
/// carries mass, a mesh without options.volumes, more than kMaxJoints joints or kMaxVolumes
/// volumes, a zero axis, negative masses, inertias that are not symmetric positive
/// semi-definite. Name, gravity, task and arm joints are the caller's to set.
RobotModel robotFromUrdf(const std::string& urdf_text, const UrdfRobotOptions& options,
                         const std::string& source);

/// The same from a file (at most 4 MB).
RobotModel robotFromUrdfFile(const std::string& path, const UrdfRobotOptions& options);

}  // namespace cotrans
