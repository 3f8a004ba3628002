// Teams used by several tests: the paper's example (from the embedded scenarios/paper.yaml) and
// a two-agent aerial team in 6-D.
#pragma once

#include <numbers>
#include <string>

#include "cotrans/io/scenario_yaml.hpp"
#include "cotrans/model/team.hpp"

namespace cotrans::test {

/// The paper's example (Section 5) as model data, taken from the embedded scenarios/paper.yaml
/// (paperScenario()): three ground vehicles with planar 2R arms grasping a plate.
struct PaperTeam {
  TeamModel team;
  std::vector<CoupledAgentModel> agents;  ///< each agent's own model (robot, object, grasp, c_i)
  std::vector<VecJ<double>> q_start;      ///< the scenario's start configurations
  /// the goal configurations: the start ones with the bases moved by the object's goal
  /// translation along x (5 m), the arms as at the start
  std::vector<VecJ<double>> q_goal;
  VecT<double> x_O_start, x_O_goal;  ///< [x, y, z, phi]
  Ellipsoid obstacle;                ///< sphere: centre [2.5, -2.2071, 1], radius sqrt(0.2)
  double joint_eps = 0.0;            ///< epsilons.joint
};

/// The paper's scenario, or its gravity-free variant (gravity 0 for the robots and the object:
/// energy tests).
inline Scenario paperScenarioWithGravity(bool gravity) {
  if (gravity) return paperScenario();
  return paperScenario().edited([](ScenarioSpec& s) { s.gravity.setZero(); });
}

/// The paper's example from the embedded paper scenario; `gravity` false: the gravity-free
/// variant.
inline PaperTeam paperTeam(bool gravity = true) {
  const Scenario sc = paperScenarioWithGravity(gravity);
  PaperTeam t;
  t.team = sc.team();
  t.agents = sc.agents();
  t.q_start = sc.q0();
  t.x_O_start = sc.spec().object.start;
  t.x_O_goal = sc.x_des();
  for (const VecJ<double>& q : t.q_start) {
    VecJ<double> qg = q;
    qg(0) += t.x_O_goal(0) - t.x_O_start(0);
    t.q_goal.push_back(qg);
  }
  t.obstacle = sc.obstacles().at(0);
  t.joint_eps = sc.spec().joint_eps;
  return t;
}

struct AerialTeam {
  TeamModel team;
  std::vector<CoupledAgentModel> agents;
  std::vector<VecJ<double>> q;
};

/// Two aerial manipulators (6-DOF base + 3-joint arm, n = 9, m = 6) holding a box between them;
/// the grasps are defined from the agents' end-effector poses at q, so the start is consistent.
inline AerialTeam makeAerialTeam(bool gravity = true) {
  AerialTeam t;
  ObjectModel obj;
  obj.name = "box";
  obj.mass = 0.8;
  obj.inertia = Eigen::Vector3d(0.02, 0.05, 0.06).asDiagonal();
  obj.volume.semi_axes = Eigen::Vector3d(0.4, 0.2, 0.15);
  obj.task = {TaskComponent::kVx, TaskComponent::kVy, TaskComponent::kVz,
              TaskComponent::kWx, TaskComponent::kWy, TaskComponent::kWz};
  obj.gravity = gravity ? Eigen::Vector3d(0, 0, -9.81) : Eigen::Vector3d::Zero();
  t.team.object = obj;
  const Eigen::Vector3d p_O(0.0, 0.0, 0.4);
  const Eigen::Matrix3d R_O = rotationFromEulerXYZ<double>(Vec3<double>(0.1, -0.05, 0.2));
  VecJ<double> qa(9), qb(9);
  qa << -0.55, 0.05, 1.0, 0.05, 0.1, 0.1, 0.3, 0.6, 0.9;
  qb << 0.6, -0.05, 1.05, -0.05, 0.05, std::numbers::pi - 0.1, -0.2, 0.5, 1.0;
  t.q = {qa, qb};
  const double c[2] = {0.6, 0.4};
  for (int i = 0; i < 2; ++i) {
    RobotModel r = makeFloatingBaseManipulator("aerial" + std::to_string(i + 1),
                                               defaultAerialManipulatorParams());
    r.gravity = obj.gravity;
    RobotData d(r);
    forwardKinematics(r, d, t.q[static_cast<std::size_t>(i)]);
    Grasp g;
    g.R_EO = d.R_E.transpose() * R_O;
    g.p_EO = d.R_E.transpose() * (p_O - d.p_E);
    t.team.robots.push_back(r);
    t.team.grasps.push_back(g);
    CoupledAgentModel a;
    a.robot = r;
    a.object = obj;
    a.grasp = g;
    a.c = c[i];
    t.agents.push_back(a);
  }
  t.team.validate();
  return t;
}

/// A general 6-joint chain with the full 6-D task: a prismatic joint at index `prismatic` (0: a
/// lift at the base; in mid-chain it moves with revolute parents and has Coriolis terms of its
/// own), five revolute joints about tilted axes with offsets. Named "six" for prismatic 0, else
/// "six_p<prismatic>".
inline RobotModel sixJointArm(int prismatic = 0) {
  RobotModel r;
  // names appended piecewise: GCC 12 warns falsely (-Wrestrict) on "j" + std::to_string(k)
  r.name = "six";
  if (prismatic != 0) {
    r.name += "_p";
    r.name += std::to_string(prismatic);
  }
  const Eigen::Vector3d axes[6] = {Eigen::Vector3d::UnitZ(), Eigen::Vector3d::UnitZ(),
                                   Eigen::Vector3d::UnitY(), Eigen::Vector3d(0, 0.6, 0.8),
                                   Eigen::Vector3d::UnitX(), Eigen::Vector3d(0.8, 0, 0.6)};
  for (int k = 0; k < 6; ++k) {
    Pose o;
    o.p = Eigen::Vector3d(0.1 * k, 0.05, 0.2);
    o.R = Eigen::AngleAxisd(0.3 * k, Eigen::Vector3d::UnitX()).toRotationMatrix();
    const JointType type = k == prismatic ? JointType::kPrismatic : JointType::kRevolute;
    std::string jn = "j";
    jn += std::to_string(k);
    r.joints.push_back(makeJoint(jn, type, axes[k], o, -2.0, 2.0, 2.0));
    Link l;
    l.name = "l";
    l.name += std::to_string(k);
    l.mass = 1.0 + k;
    l.com = Eigen::Vector3d(0.05, 0.0, 0.1);
    l.inertia = 0.01 * Eigen::Matrix3d::Identity();
    r.links.push_back(l);
  }
  r.ee.p = Eigen::Vector3d(0.1, 0.0, 0.1);
  r.task = {TaskComponent::kVx, TaskComponent::kVy, TaskComponent::kVz,
            TaskComponent::kWx, TaskComponent::kWy, TaskComponent::kWz};
  r.validate();
  return r;
}

/// An underwater vehicle-manipulator: the floating-base preset with the default arm, in
/// seawater (rho = 1025 kg/m^3), its base and arm links nearly neutrally buoyant and each centre
/// of buoyancy off its centre of mass (the base's 5 cm above it and a little aside, so every
/// component of the buoyancy's moment is exercised). Named "underwater".
inline RobotModel underwaterManipulator() {
  FloatingBaseManipulatorParams p = defaultAerialManipulatorParams();
  p.base_buoyancy_volume = 0.0038;
  p.base_buoyancy_center = Eigen::Vector3d(0.01, -0.02, 0.05);
  for (ArmJointSpec& a : p.arm) a.buoyancy_volume = 0.9 * a.mass / 1025.0;
  RobotModel r = makeFloatingBaseManipulator("underwater", p);
  r.fluid_density = 1025.0;
  return r;
}

/// `r` with every link that has mass given a displaced volume (of 0.7 times its mass in water)
/// and a centre of buoyancy away from its centre of mass, in water; named r.name + "_buoyant".
inline RobotModel withBuoyancy(RobotModel r) {
  r.name += "_buoyant";
  r.fluid_density = 1000.0;
  for (std::size_t k = 0; k < r.links.size(); ++k) {
    Link& l = r.links[k];
    if (l.mass == 0.0) continue;
    l.buoyancy_volume = 0.7 * l.mass / 1000.0;
    l.buoyancy_center = l.com + Eigen::Vector3d(0.03, -0.02 * static_cast<double>(k), 0.05);
  }
  r.validate();
  return r;
}

}  // namespace cotrans::test
