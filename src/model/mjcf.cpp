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

Pose compose(const Pose& a, const Pose& b) {
  Pose c;
  c.p = a.p + a.R * b.p;
  c.R = a.R * b.R;
  return c;
}

bool hasMass(const Link& l) {
  return l.mass > 0.0;
}

}  // namespace

std::string robotBodyMjcf(const RobotModel& robot, const MjcfOptions& options) {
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
         << "\" axis=\"" << vec(C.R * jt.axis) << "\"/>\n";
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
    if (k1 == n - 1) {
      const Pose ee = compose(C, robot.ee);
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

}  // namespace cotrans
