#include "cotrans/model/mjcf.hpp"

#include <sstream>
#include <stdexcept>

#include <Eigen/Geometry>

namespace cotrans {

namespace {

std::string num(double v) {
  std::ostringstream os;
  os.precision(17);
  os << v;
  return os.str();
}
std::string vec(const Eigen::Vector3d& v) {
  return num(v.x()) + " " + num(v.y()) + " " + num(v.z());
}
std::string quat(const Eigen::Matrix3d& R) {
  const Eigen::Quaterniond q(R);
  return num(q.w()) + " " + num(q.x()) + " " + num(q.y()) + " " + num(q.z());
}

bool hasMass(const Link& l) {
  return l.mass > 0.0;
}

// the body tree of robotBodyMjcf; also returns E in the last body's frame
std::string bodyTree(const RobotModel& robot, const MjcfOptions& options, Pose& ee_in_last) {
  const int n = robot.nq();
  if (!hasMass(robot.links[static_cast<std::size_t>(n - 1)]))
    throw std::invalid_argument("robot '" + robot.name +
                                "': the last link must have mass for MuJoCo");
  std::ostringstream os;
  Pose C_prev;  // last link frame in the previous body's frame
  int depth = 0;
  int k = 0;
  while (k < n) {
    // group joints k..k1: every link before k1 in the group is massless
    int k1 = k;
    while (!hasMass(robot.links[static_cast<std::size_t>(k1)])) ++k1;
    for (int j = k; j < k1; ++j)
      if (!robot.links[static_cast<std::size_t>(j)].volumes.empty())
        throw std::invalid_argument("robot '" + robot.name + "': massless link '" +
                                    robot.links[static_cast<std::size_t>(j)].name +
                                    "' has volumes; MuJoCo merges it into the next body");
    for (int j = k; j < k1; ++j)
      if (robot.links[static_cast<std::size_t>(j)].buoyancy_volume > 0.0)
        throw std::invalid_argument("robot '" + robot.name + "': massless link '" +
                                    robot.links[static_cast<std::size_t>(j)].name +
                                    "' has buoyancy; MuJoCo merges it into the next body");
    const Pose body = compose(C_prev, robot.joints[static_cast<std::size_t>(k)].origin);
    const Link& link = robot.links[static_cast<std::size_t>(k1)];
    os << std::string(static_cast<std::size_t>(2 * depth + 4), ' ') << "<body name=\""
       << options.prefix << link.name << "\" pos=\"" << vec(body.p) << "\" quat=\"" << quat(body.R)
       << "\">\n";
    const std::string ind(static_cast<std::size_t>(2 * depth + 6), ' ');
    Pose C;  // joint j's frame relative to the body frame, with preceding joint motions removed
    for (int j = k; j <= k1; ++j) {
      const Joint& jt = robot.joints[static_cast<std::size_t>(j)];
      if (j > k) C = compose(C, jt.origin);
      os << ind << "<joint name=\"" << options.prefix << jt.name << "\" type=\""
         << (jt.type == JointType::kRevolute ? "hinge" : "slide") << "\" pos=\"" << vec(C.p)
         << "\" axis=\"" << vec(C.R * jt.axis) << "\"";
      if (options.joint_damping > 0.0) os << " damping=\"" << num(options.joint_damping) << "\"";
      if (options.joint_frictionloss > 0.0)
        os << " frictionloss=\"" << num(options.joint_frictionloss) << "\"";
      os << "/>\n";
    }
    // inertial and geoms of link k1, whose frame is body * C
    const Eigen::Matrix3d I = C.R * link.inertia * C.R.transpose();
    os << ind << "<inertial pos=\"" << vec(C.p + C.R * link.com) << "\" mass=\"" << num(link.mass)
       << "\" fullinertia=\"" << num(I(0, 0)) << " " << num(I(1, 1)) << " " << num(I(2, 2)) << " "
       << num(I(0, 1)) << " " << num(I(0, 2)) << " " << num(I(1, 2)) << "\"/>\n";
    if (options.volume_geoms) {
      for (const Ellipsoid& e : link.volumes) {
        os << ind << "<geom type=\"ellipsoid\" size=\"" << vec(e.semi_axes) << "\" pos=\""
           << vec(C.p + C.R * e.center) << "\" quat=\"" << quat(C.R * e.R)
           << "\" contype=\"0\" conaffinity=\"0\" group=\"1\" rgba=\"0.3 0.5 0.8 0.4\"/>\n";
      }
    }
    if (link.buoyancy_volume > 0.0)
      os << ind << "<site name=\"" << options.prefix << link.name << kMjcfBuoyancySuffix
         << "\" pos=\"" << vec(C.p + C.R * link.buoyancy_center)
         << "\" size=\"0.01\" group=\"3\"/>\n";
    if (k1 == n - 1) {
      const Pose ee = compose(C, robot.ee);
      ee_in_last = ee;
      os << ind << "<site name=\"" << options.prefix << "ee\" pos=\"" << vec(ee.p) << "\" quat=\""
         << quat(ee.R) << "\" size=\"0.02\"/>\n";
    }
    C_prev = C;
    ++depth;
    k = k1 + 1;
  }
  for (int d = depth - 1; d >= 0; --d)
    os << std::string(static_cast<std::size_t>(2 * d + 4), ' ') << "</body>\n";
  return os.str();
}

}  // namespace

std::string robotBodyMjcf(const RobotModel& robot, const MjcfOptions& options) {
  Pose ee;
  return bodyTree(robot, options, ee);
}

std::string robotToMjcf(const RobotModel& robot, const MjcfOptions& options) {
  std::ostringstream os;
  os << "<mujoco model=\"" << robot.name << "\">\n"
     << "  <compiler angle=\"radian\" inertiafromgeom=\"false\"/>\n"
     << "  <option timestep=\"" << num(options.timestep) << "\" gravity=\"" << vec(robot.gravity)
     << "\" integrator=\"RK4\">\n"
     << "    <flag contact=\"" << (options.contacts ? "enable" : "disable") << "\"/>\n"
     << "  </option>\n"
     << "  <worldbody>\n"
     << robotBodyMjcf(robot, options) << "  </worldbody>\n"
     << "  <actuator>\n";
  for (const Joint& j : robot.joints)
    os << "    <motor name=\"" << options.prefix << j.name << "_motor\" joint=\"" << options.prefix
       << j.name << "\" gear=\"1\"/>\n";
  os << "  </actuator>\n</mujoco>\n";
  return os.str();
}

std::string teamAgentPrefix(int i) {
  std::string p = "a";  // appended piecewise: GCC 12 warns falsely (-Wrestrict) on "a" + s + "_"
  p += std::to_string(i + 1);
  p += '_';
  return p;
}

Pose endEffectorInLastBody(const RobotModel& robot) {
  Pose ee;
  bodyTree(robot, MjcfOptions{}, ee);
  return ee;
}

std::string teamToMjcf(const TeamModel& team, const std::vector<Ellipsoid>& obstacles,
                       const TeamMjcfOptions& options) {
  team.validate();
  const ObjectModel& obj = team.object;
  std::ostringstream os;
  os << "<mujoco model=\"team\">\n"
     << "  <compiler angle=\"radian\" inertiafromgeom=\"false\"/>\n"
     << "  <option timestep=\"" << num(options.timestep) << "\" gravity=\"" << vec(obj.gravity)
     << "\" integrator=\"Euler\" tolerance=\"1e-10\">\n"
     << "    <flag contact=\"disable\"/>\n"
     << "  </option>\n"
     << "  <worldbody>\n";
  std::vector<Pose> rel(team.robots.size());
  for (int i = 0; i < team.agents(); ++i) {
    const auto ui = static_cast<std::size_t>(i);
    MjcfOptions ro;
    ro.prefix = teamAgentPrefix(i);
    ro.volume_geoms = options.volume_geoms;
    ro.joint_damping = options.joint_damping;
    ro.joint_frictionloss = options.joint_frictionloss;
    Pose ee;
    os << bodyTree(team.robots[ui], ro, ee);
    Pose grasp;
    grasp.p = team.grasps[ui].p_EO;
    grasp.R = team.grasps[ui].R_EO;
    rel[ui] = compose(ee, grasp);
  }
  const Eigen::Matrix3d& I = obj.inertia;
  os << "    <body name=\"" << kMjcfObjectName << "\">\n"
     << "      <freejoint name=\"" << kMjcfObjectName << "\"/>\n"
     << "      <inertial pos=\"0 0 0\" mass=\"" << num(obj.mass) << "\" fullinertia=\""
     << num(I(0, 0)) << " " << num(I(1, 1)) << " " << num(I(2, 2)) << " " << num(I(0, 1)) << " "
     << num(I(0, 2)) << " " << num(I(1, 2)) << "\"/>\n";
  if (options.volume_geoms)
    os << "      <geom type=\"ellipsoid\" size=\"" << vec(obj.volume.semi_axes) << "\" pos=\""
       << vec(obj.volume.center) << "\" quat=\"" << quat(obj.volume.R)
       << "\" contype=\"0\" conaffinity=\"0\" group=\"1\" rgba=\"0.9 0.6 0.1 0.6\"/>\n";
  os << "    </body>\n";
  for (std::size_t k = 0; k < obstacles.size(); ++k) {
    const Ellipsoid& e = obstacles[k];
    os << "    <geom name=\"obstacle" << k + 1 << "\" type=\"ellipsoid\" size=\""
       << vec(e.semi_axes) << "\" pos=\"" << vec(e.center) << "\" quat=\"" << quat(e.R)
       << "\" contype=\"0\" conaffinity=\"0\" rgba=\"0.8 0.2 0.2 0.5\"/>\n";
  }
  os << "  </worldbody>\n  <equality>\n";
  for (int i = 0; i < team.agents(); ++i) {
    const auto ui = static_cast<std::size_t>(i);
    const Pose& r = rel[ui];
    os << "    <weld name=\"" << teamAgentPrefix(i) << "grasp\" body1=\"" << teamAgentPrefix(i)
       << team.robots[ui].links.back().name << "\" body2=\"" << kMjcfObjectName << "\" relpose=\""
       << vec(r.p) << " " << quat(r.R) << "\" solref=\"" << num(options.weld_solref(0)) << " "
       << num(options.weld_solref(1)) << "\" solimp=\"" << num(options.weld_solimp(0)) << " "
       << num(options.weld_solimp(1)) << " " << num(options.weld_solimp(2)) << "\"/>\n";
  }
  os << "  </equality>\n  <actuator>\n";
  for (int i = 0; i < team.agents(); ++i)
    for (const Joint& j : team.robots[static_cast<std::size_t>(i)].joints)
      os << "    <motor name=\"" << teamAgentPrefix(i) << j.name << "_motor\" joint=\""
         << teamAgentPrefix(i) << j.name << "\" gear=\"1\"/>\n";
  os << "  </actuator>\n</mujoco>\n";
  return os.str();
}

}  // namespace cotrans
