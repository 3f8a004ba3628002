// MuJoCo MJCF generated from a RobotModel or a whole TeamModel: the one description of a robot
// feeds our own dynamics, the dynamics cross-checks and the MuJoCo plant (sim/mujoco_plant.hpp).
//
// MuJoCo rejects moving bodies without mass, so joints whose links are massless (the x, y slides
// of a ground base, the six joints of a floating base) are merged into the next body with mass:
// MuJoCo applies several joints of one body in sequence, each about its own anchor and axis in
// the body frame, which reproduces the chain exactly when every joint's fixed transform is folded
// into the anchors and axes of the joints after it.
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>

#include "cotrans/model/robot.hpp"
#include "cotrans/model/team_model.hpp"

namespace cotrans {

struct MjcfOptions {
  double timestep = 1e-3;
  bool contacts = false;            ///< MuJoCo contacts (off: our volumes are only for constraints)
  bool volume_geoms = true;         ///< bounding ellipsoids as visual geoms (no mass, no contact)
  std::string prefix;               ///< prepended to every body/joint name (several agents)
  double joint_damping = 0.0;       ///< viscous damping on every joint (N m s/rad, N s/m)
  double joint_frictionloss = 0.0;  ///< dry friction on every joint (N m, N)
};

/// Suffix of the site at a link's centre of buoyancy (prefix + link name + suffix), present for
/// every link with a buoyancy volume: MuJoCo 2.2.2 has no per-body buoyancy of its own (its
/// fluid model infers volumes from the inertia), so the plant applies rho V gravity there
/// (sim/mujoco_model.hpp, MujocoBuoyancy).
inline constexpr const char* kMjcfBuoyancySuffix = "_cob";

/// The <body> tree of one robot (joints, inertials, volume geoms, an end-effector site, a site at
/// each centre of buoyancy), to be placed inside <worldbody>. Throws std::invalid_argument if the
/// chain ends in massless links or a massless link has volumes or buoyancy.
std::string robotBodyMjcf(const RobotModel& robot, const MjcfOptions& options);

/// A complete MJCF document with one robot and a motor on each joint.
std::string robotToMjcf(const RobotModel& robot, const MjcfOptions& options = {});

/// Options of the team model (the MuJoCo plant).
struct TeamMjcfOptions {
  double timestep = 1e-3;  ///< MuJoCo's step (semi-implicit Euler)
  /// The weld equalities' solref (time constant s, damping ratio) and solimp (d0, dwidth, width):
  /// stiff, near-rigid grasps (impedance 0.9999 is MuJoCo's largest). MuJoCo clamps the time
  /// constant to at least 2 timesteps.
  Eigen::Vector2d weld_solref = Eigen::Vector2d(0.002, 1.0);
  Eigen::Vector3d weld_solimp = Eigen::Vector3d(0.9999, 0.9999, 0.001);
  double joint_damping = 0.0;
  double joint_frictionloss = 0.0;
  bool volume_geoms = true;  ///< bounding ellipsoids of every body as visual geoms
};

/// Name prefix of agent i's bodies, joints, motors and site ("a1_" for i = 0).
std::string teamAgentPrefix(int i);
/// Name of the object's body, free joint and weld prefix.
inline constexpr const char* kMjcfObjectName = "object";

/// Pose of agent i's end-effector frame E in the frame of its last MuJoCo body (where the weld
/// attaches), the same value the generated `ee` site has.
Pose endEffectorInLastBody(const RobotModel& robot);

/// The whole team as one MJCF document: every agent's chain (prefix teamAgentPrefix(i), one motor
/// per joint, gear 1, driven by tau_i = J_i^T u_i), the object as a free body with its mass and
/// inertia, one weld equality per agent between its last body and the object at the grasp
/// transform (relpose = E in the last body composed with (p_EO, R_EO)), and the obstacles as
/// visual ellipsoid geoms. Contacts are off: obstacles and volumes are constraints of the
/// controllers, checked by the closed loop, not contact surfaces. Agents come first in qpos and
/// qvel, in team order, then the object's free joint (7 positions, 6 velocities).
std::string teamToMjcf(const TeamModel& team, const std::vector<Ellipsoid>& obstacles,
                       const TeamMjcfOptions& options = {});

}  // namespace cotrans
