#include "cotrans/model/robot.hpp"

#include <cmath>
#include <random>
#include <sstream>
#include <stdexcept>

#include <Eigen/Eigenvalues>

#include "cotrans/common/math.hpp"
#include "cotrans/model/robot_algorithms.hpp"

namespace cotrans {

Eigen::Matrix3d Ellipsoid::shape() const {
  return R * semi_axes.cwiseProduct(semi_axes).asDiagonal() * R.transpose();
}

namespace {

[[noreturn]] void fail(const std::string& robot, const std::string& field, const std::string& why) {
  throw std::invalid_argument("robot '" + robot + "': " + field + ": " + why);
}

bool isRotation(const Eigen::Matrix3d& R) {
  return (R.transpose() * R - Eigen::Matrix3d::Identity()).norm() < 1e-9 &&
         std::abs(R.determinant() - 1.0) < 1e-9;
}

Eigen::Matrix3d rodInertia(double mass, double length, double radius) {
  const double transverse = mass * (3.0 * radius * radius + length * length) / 12.0;
  return Eigen::Vector3d(transverse, transverse, 0.5 * mass * radius * radius).asDiagonal();
}

Link makeRodLink(const std::string& name, double mass, double length, double radius,
                 double volume_radius) {
  Link ln;
  ln.name = name;
  ln.mass = mass;
  ln.com = Eigen::Vector3d(0, 0, 0.5 * length);
  ln.inertia = rodInertia(mass, length, radius);
  Ellipsoid e;
  e.center = ln.com;
  e.semi_axes = Eigen::Vector3d(volume_radius, volume_radius, 0.5 * length + volume_radius);
  ln.volumes.push_back(e);
  return ln;
}

}  // namespace

Joint makeJoint(const std::string& name, JointType type, const Eigen::Vector3d& axis,
                const Pose& origin, double lower, double upper, double vmax) {
  Joint j;
  j.name = name;
  j.type = type;
  j.axis = axis;
  j.origin = origin;
  j.lower = lower;
  j.upper = upper;
  j.velocity_limit = vmax;
  return j;
}

void RobotModel::validate() const {
  const std::string& rn = name;
  if (joints.empty()) fail(rn, "joints", "at least one joint expected");
  if (joints.size() > static_cast<std::size_t>(kMaxJoints))
    fail(rn, "joints", "at most " + std::to_string(kMaxJoints) + " joints supported");
  if (links.size() != joints.size())
    fail(rn, "links", "one link per joint expected (" + std::to_string(joints.size()) + ")");
  if (task.empty() || task.size() > 6) fail(rn, "task", "1 to 6 task-space components expected");
  for (std::size_t a = 0; a < task.size(); ++a)
    for (std::size_t b = a + 1; b < task.size(); ++b)
      if (task[a] == task[b]) fail(rn, "task", "component listed twice");
  if (!ee.p.allFinite() || !isRotation(ee.R)) fail(rn, "ee", "finite position and rotation");
  if (!gravity.allFinite()) fail(rn, "gravity", "finite vector expected");
  if (!(fluid_density >= 0.0) || !std::isfinite(fluid_density))
    fail(rn, "fluid_density", "finite, >= 0");
  for (std::size_t k = 0; k < joints.size(); ++k) {
    const Joint& j = joints[k];
    const std::string f = "joints[" + std::to_string(k) + "] (" + j.name + ")";
    if (std::abs(j.axis.norm() - 1.0) > 1e-9) fail(rn, f + ".axis", "unit vector expected");
    if (!j.origin.p.allFinite() || !isRotation(j.origin.R))
      fail(rn, f + ".origin", "finite position and a rotation matrix expected");
    if (std::isnan(j.lower) || std::isnan(j.upper) || !(j.lower < j.upper))
      fail(rn, f + ".limits", "lower < upper expected");
    if (!(j.velocity_limit > 0.0)) fail(rn, f + ".velocity_limit", "positive value expected");
    if (!(j.effort_limit > 0.0)) fail(rn, f + ".effort_limit", "positive value expected");
    if (!(j.effort_rate_limit > 0.0)) fail(rn, f + ".effort_rate_limit", "positive value expected");
    const Link& l = links[k];
    const std::string g = "links[" + std::to_string(k) + "] (" + l.name + ")";
    if (!(l.mass >= 0.0) || !std::isfinite(l.mass)) fail(rn, g + ".mass", "finite, >= 0");
    if (!l.com.allFinite()) fail(rn, g + ".com", "finite vector expected");
    if (!l.inertia.allFinite() || (l.inertia - l.inertia.transpose()).norm() > 1e-12)
      fail(rn, g + ".inertia", "finite symmetric matrix expected");
    const Eigen::Vector3d ev =
        Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(l.inertia).eigenvalues();
    if (ev.minCoeff() < -1e-12) fail(rn, g + ".inertia", "positive semi-definite expected");
    if (ev(0) + ev(1) < ev(2) - 1e-9) fail(rn, g + ".inertia", "triangle inequality violated");
    if (l.mass == 0.0 && !l.inertia.isZero(0.0))
      fail(rn, g + ".inertia", "a massless link must have zero inertia");
    if (!(l.buoyancy_volume >= 0.0) || !std::isfinite(l.buoyancy_volume))
      fail(rn, g + ".buoyancy_volume", "finite, >= 0");
    if (!l.buoyancy_center.allFinite()) fail(rn, g + ".buoyancy_center", "finite vector expected");
    for (std::size_t e = 0; e < l.volumes.size(); ++e) {
      const Ellipsoid& el = l.volumes[e];
      if (!(el.semi_axes.minCoeff() > 0.0) || !el.center.allFinite() || !isRotation(el.R))
        fail(rn, g + ".volumes[" + std::to_string(e) + "]", "positive semi-axes, a rotation");
    }
  }
  std::size_t volume_count = 0;
  for (const Link& l : links) volume_count += l.volumes.size();
  if (volume_count > static_cast<std::size_t>(2 * kMaxJoints))
    fail(rn, "links[].volumes", "at most " + std::to_string(2 * kMaxJoints) + " ellipsoids in all");
  for (int a : arm_joints)
    if (a < 0 || a >= nq()) fail(rn, "arm_joints", "joint index out of range");
  if (!(arm_speed_limit > 0.0)) fail(rn, "arm_speed_limit", "positive value expected");
  if (!(nullspace_damping >= 0.0 && std::isfinite(nullspace_damping)))
    fail(rn, "nullspace_damping", "finite non-negative value expected");
  if (!(nullspace_stiffness >= 0.0 && std::isfinite(nullspace_stiffness)))
    fail(rn, "nullspace_stiffness", "finite non-negative value expected");
  if (nullspace_posture.size() != 0 &&
      (nullspace_posture.size() != nq() || !nullspace_posture.allFinite()))
    fail(rn, "nullspace_posture",
         "empty or " + std::to_string(nq()) + " finite joint positions expected");
  // the rows of [v; omega] left out of the task space must vanish: the agent cannot move there
  RobotData d(*this);
  std::mt19937 rng(12345);
  std::uniform_real_distribution<double> uni(-1.0, 1.0);
  for (int trial = 0; trial < 8; ++trial) {
    VecJ<double> q(nq());
    for (int k = 0; k < nq(); ++k) {
      const Joint& j = joints[static_cast<std::size_t>(k)];
      const double lo = std::isfinite(j.lower) ? j.lower : -2.0;
      const double hi = std::isfinite(j.upper) ? j.upper : 2.0;
      q(k) = 0.5 * (lo + hi) + 0.5 * (hi - lo) * uni(rng);
    }
    forwardKinematics(*this, d, q);
    computeJacobian(*this, d);
    for (int row = 0; row < 6; ++row) {
      bool selected = false;
      for (TaskComponent c : task) selected = selected || static_cast<int>(c) == row;
      if (!selected && d.J6.row(row).norm() > 1e-9) {
        std::ostringstream os;
        os << "component " << row << " of [v; omega] is left out but the chain moves in it";
        fail(rn, "task", os.str());
      }
    }
  }
}

void coriolisMatrix(const RobotModel& model, RobotDataTpl<AD>& ad, const VecJ<double>& q,
                    const VecJ<double>& qd, MatJJ<double>& N) {
  const int n = model.nq();
  VecJ<AD> qa(n);
  seedAD(qa, q, 0, n);
  forwardKinematics(model, ad, qa);
  computeMassMatrix(model, ad);
  // dB[i](j, k) = d B_jk / d q_i
  std::array<MatJJ<double>, kMaxJoints> dB;
  for (int i = 0; i < n; ++i) {
    dB[static_cast<std::size_t>(i)].setZero(n, n);
    for (int j = 0; j < n; ++j)
      for (int k = 0; k < n; ++k) {
        const ADDer& der = ad.B(j, k).derivatives();
        if (der.size() == n) dB[static_cast<std::size_t>(i)](j, k) = der(i);
      }
  }
  N.setZero(n, n);
  for (int k = 0; k < n; ++k)
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i) {
        const auto ui = static_cast<std::size_t>(i);
        const auto uj = static_cast<std::size_t>(j);
        const auto uk = static_cast<std::size_t>(k);
        N(k, j) += 0.5 * (dB[ui](k, j) + dB[uj](k, i) - dB[uk](i, j)) * qd(i);
      }
}

RobotModel makePlanarMobileManipulator(const std::string& name,
                                       const PlanarMobileManipulatorParams& p) {
  const double inf = std::numeric_limits<double>::infinity();
  RobotModel r;
  r.name = name;
  const Eigen::Vector3d ex = Eigen::Vector3d::UnitX(), ey = Eigen::Vector3d::UnitY();
  r.joints.push_back(
      makeJoint("x_B", JointType::kPrismatic, ex, Pose{}, -inf, inf, p.base_speed_limit));
  r.joints.push_back(
      makeJoint("y_B", JointType::kPrismatic, ey, Pose{}, -inf, inf, p.base_speed_limit));
  Pose shoulder;
  shoulder.p = Eigen::Vector3d(0, 0, p.h);
  r.joints.push_back(makeJoint("a1", JointType::kRevolute, ex, shoulder, p.a1_lower, p.a1_upper,
                               p.arm_speed_limit));
  Pose elbow;
  elbow.p = Eigen::Vector3d(0, 0, p.l1);
  r.joints.push_back(
      makeJoint("a2", JointType::kRevolute, ex, elbow, p.a2_lower, p.a2_upper, p.arm_speed_limit));

  Link carriage;  // massless: the x and y slides move one base body
  carriage.name = "carriage";
  r.links.push_back(carriage);
  Link base;
  base.name = "base";
  base.mass = p.base_mass;
  base.com = Eigen::Vector3d(0, 0, 0.5 * p.base_size.z());
  const Eigen::Vector3d s2 = p.base_size.cwiseProduct(p.base_size);
  base.inertia =
      (p.base_mass / 12.0 * Eigen::Vector3d(s2.y() + s2.z(), s2.x() + s2.z(), s2.x() + s2.y()))
          .asDiagonal();
  Ellipsoid bv;
  bv.center = base.com;
  bv.semi_axes = p.base_volume;
  base.volumes.push_back(bv);
  r.links.push_back(base);
  r.links.push_back(makeRodLink("link1", p.link_mass, p.l1, p.link_radius, p.link_volume_radius));
  r.links.push_back(makeRodLink("link2", p.link_mass, p.l2, p.link_radius, p.link_volume_radius));
  r.ee.p = Eigen::Vector3d(0, 0, p.l2);
  r.task = {TaskComponent::kVx, TaskComponent::kVy, TaskComponent::kVz, TaskComponent::kWx};
  r.arm_joints = {2, 3};
  r.arm_speed_limit = p.arm_speed_limit;
  r.validate();
  return r;
}

RobotModel makeFloatingBaseManipulator(const std::string& name,
                                       const FloatingBaseManipulatorParams& p) {
  const double inf = std::numeric_limits<double>::infinity();
  RobotModel r;
  r.name = name;
  const Eigen::Vector3d e[3] = {Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitY(),
                                Eigen::Vector3d::UnitZ()};
  const char* pos_names[3] = {"x_B", "y_B", "z_B"};
  const char* ang_names[3] = {"phi_B", "theta_B", "psi_B"};
  for (int k = 0; k < 3; ++k) {
    r.joints.push_back(
        makeJoint(pos_names[k], JointType::kPrismatic, e[k], Pose{}, -inf, inf, inf));
    Link l;
    l.name = std::string(pos_names[k]) + "_frame";
    r.links.push_back(l);
  }
  for (int k = 0; k < 3; ++k) {
    const double lim = k == 1 ? p.theta_limit : inf;
    r.joints.push_back(makeJoint(ang_names[k], JointType::kRevolute, e[k], Pose{}, -lim, lim, inf));
    Link l;
    l.name = std::string(ang_names[k]) + "_frame";
    r.links.push_back(l);
  }
  Link& base = r.links.back();  // after psi_B: the base body itself
  base.name = "base";
  base.mass = p.base_mass;
  base.inertia = p.base_inertia;
  Ellipsoid bv;
  bv.semi_axes = p.base_volume;
  base.volumes.push_back(bv);
  base.buoyancy_volume = p.base_buoyancy_volume;
  base.buoyancy_center = p.base_buoyancy_center;
  for (std::size_t k = 0; k < p.arm.size(); ++k) {
    const ArmJointSpec& a = p.arm[k];
    const std::string jn = "alpha" + std::to_string(k + 1);
    r.joints.push_back(
        makeJoint(jn, JointType::kRevolute, a.axis, a.origin, a.lower, a.upper, p.arm_speed_limit));
    r.links.push_back(makeRodLink("arm_link" + std::to_string(k + 1), a.mass, a.length,
                                  p.link_radius, p.link_radius + 0.03));
    if (a.buoyancy_volume > 0.0) {  // centred on the rod
      r.links.back().buoyancy_volume = a.buoyancy_volume;
      r.links.back().buoyancy_center = r.links.back().com;
    }
    r.arm_joints.push_back(static_cast<int>(6 + k));
  }
  r.ee.p = Eigen::Vector3d(0, 0, p.arm.empty() ? 0.0 : p.arm.back().length);
  r.task = {TaskComponent::kVx, TaskComponent::kVy, TaskComponent::kVz,
            TaskComponent::kWx, TaskComponent::kWy, TaskComponent::kWz};
  r.arm_speed_limit = p.arm_speed_limit;
  r.nullspace_damping = p.nullspace_damping;
  r.nullspace_stiffness = p.nullspace_stiffness;
  r.validate();
  return r;
}

FloatingBaseManipulatorParams defaultAerialManipulatorParams() {
  FloatingBaseManipulatorParams p;
  ArmJointSpec yaw;
  yaw.axis = Eigen::Vector3d::UnitZ();
  yaw.origin.p = Eigen::Vector3d(0.05, 0.02, -0.15);
  yaw.origin.R = axisAngle<double>(Eigen::Vector3d::UnitX(), 3.0);  // arm hangs below the base
  yaw.length = 0.1;
  yaw.mass = 0.3;
  ArmJointSpec pitch1;
  pitch1.axis = Eigen::Vector3d::UnitY();
  pitch1.origin.p = Eigen::Vector3d(0, 0, 0.1);
  pitch1.length = 0.35;
  pitch1.mass = 0.4;
  pitch1.lower = -2.0;
  pitch1.upper = 2.0;
  ArmJointSpec pitch2 = pitch1;
  pitch2.origin.p = Eigen::Vector3d(0, 0, 0.35);
  pitch2.origin.R = axisAngle<double>(Eigen::Vector3d::UnitX(), 0.2);
  pitch2.length = 0.3;
  pitch2.mass = 0.3;
  p.arm = {yaw, pitch1, pitch2};
  return p;
}

}  // namespace cotrans
