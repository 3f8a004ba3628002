#include "cotrans/sim/mujoco_model.hpp"

#include <mujoco/mujoco.h>

#include <filesystem>
#include <map>
#include <string>

#include <gtest/gtest.h>

#include "../team_fixtures.hpp"
#include "../test_util.hpp"
#include "cotrans/io/urdf_robot.hpp"
#include "cotrans/model/mjcf.hpp"
#include "cotrans/model/robot_algorithms.hpp"

namespace cotrans {
namespace {

// a chain that exercises the MJCF merging: rotated joint frames, a massless link with an
// offset between two joints, prismatic joints along a skew axis
RobotModel makeStressRobot() {
  RobotModel r;
  r.name = "stress";
  auto joint = [](const char* name, JointType t, Eigen::Vector3d axis, Eigen::Vector3d p,
                  Eigen::Vector3d eul) {
    Joint j;
    j.name = name;
    j.type = t;
    j.axis = axis.normalized();
    j.origin.p = p;
    j.origin.R = rotationFromEulerXYZ<double>(Vec3<double>(eul));
    return j;
  };
  auto link = [](const char* name, double m, Eigen::Vector3d com, Eigen::Vector3d I) {
    Link l;
    l.name = name;
    l.mass = m;
    l.com = com;
    l.inertia = I.asDiagonal();
    return l;
  };
  r.joints = {joint("s1", JointType::kPrismatic, {0, 0.6, 0.8}, {0.1, 0, 0}, {0.2, 0, 0}),
              joint("r1", JointType::kRevolute, {1, 0, 0}, {0, 0.2, 0.1}, {0, 0.3, 0}),
              joint("r2", JointType::kRevolute, {0, 1, 1}, {0.3, 0, 0.2}, {0.1, 0.2, -0.4}),
              joint("s2", JointType::kPrismatic, {1, 0, 0}, {0, 0, 0.5}, {0, 0, 0.7}),
              joint("r3", JointType::kRevolute, {0, 0, 1}, {0.2, 0.1, 0}, {-0.5, 0, 0})};
  r.links = {link("l_s1", 0.0, {0, 0, 0}, {0, 0, 0}),
             link("l_r1", 1.5, {0.1, 0, 0.2}, {0.1, 0.2, 0.15}),
             link("l_r2", 0.0, {0, 0, 0}, {0, 0, 0}), link("l_s2", 0.0, {0, 0, 0}, {0, 0, 0}),
             link("l_r3", 0.7, {0, 0.1, 0.3}, {0.05, 0.06, 0.04})};
  r.ee.p = Eigen::Vector3d(0, 0, 0.4);
  r.task = {TaskComponent::kVx, TaskComponent::kVy, TaskComponent::kVz,
            TaskComponent::kWx, TaskComponent::kWy, TaskComponent::kWz};
  r.validate();
  return r;
}

// every shipped URDF robot (robots/*.urdf) and its end-effector link; shippedUrdfRobots fails
// the tests below when a file of robots/ is missing here
const std::map<std::string, std::string>& shippedUrdfEeLinks() {
  static const std::map<std::string, std::string> ee = {
      {"planar_mobile_manipulator.urdf", "tool"},
      {"planar_mobile_manipulator_south.urdf", "tool"},
      {"six_axis_arm.urdf", "tool0"},
      {"mobile_six_axis_arm.urdf", "tool0"}};
  return ee;
}

std::vector<RobotModel> shippedUrdfRobots() {
  std::vector<RobotModel> rs;
  for (const auto& entry : std::filesystem::directory_iterator(COTRANS_SOURCE_DIR "/robots")) {
    if (entry.path().extension() != ".urdf") continue;
    const std::string file = entry.path().filename().string();
    const auto it = shippedUrdfEeLinks().find(file);
    if (it == shippedUrdfEeLinks().end()) {
      ADD_FAILURE() << "robots/" << file << ": not in shippedUrdfEeLinks()";
      continue;
    }
    UrdfRobotOptions o;
    o.ee_link = it->second;
    rs.push_back(robotFromUrdfFile(entry.path().string(), o));
  }
  EXPECT_EQ(rs.size(), shippedUrdfEeLinks().size());
  return rs;
}

// the presets, a stress chain, and every shipped URDF robot
std::vector<RobotModel> robots() {
  std::vector<RobotModel> rs = test::paperTeam().team.robots;
  rs.push_back(makeFloatingBaseManipulator("aerial", defaultAerialManipulatorParams()));
  rs.push_back(makeStressRobot());
  for (RobotModel& r : shippedUrdfRobots()) rs.push_back(std::move(r));
  rs.push_back(test::underwaterManipulator());
  rs.push_back(test::withBuoyancy(makeStressRobot()));
  return rs;
}

// the generalized forces of the robot's buoyancy in MuJoCo at the kinematics in mj's data
Eigen::VectorXd mujocoBuoyancy(MujocoModel& mj, const RobotModel& r) {
  Eigen::VectorXd f = Eigen::VectorXd::Zero(mj.nv());
  MujocoBuoyancy(mj.model(), r, "").addTo(mj.model(), mj.data(), f.data());
  return f;
}

// foundation acceptance: B and N qd + g agree with MuJoCo's mj_fullM and qfrc_bias at 100 random
// states, the MuJoCo model generated from the same description
TEST(MujocoModel, MassMatrixAndBiasAgreeWithOurDynamics) {
  std::mt19937 rng(51);
  for (const RobotModel& r : robots()) {
    MujocoModel mj(robotToMjcf(r));
    ASSERT_EQ(mj.nv(), r.nq());
    RobotData d(r);
    for (int s = 0; s < 100; ++s) {
      const VecJ<double> q = test::randomConfiguration(r, rng, 2.0, 0.0);
      const VecJ<double> qd = test::randomVector(r.nq(), rng, 1.5);
      computeAgentTerms(r, d, q, qd);
      Eigen::MatrixXd M;
      Eigen::VectorXd bias;
      mj.jointSpaceTerms(q, qd, M, bias);
      // buoyancy is an applied force in MuJoCo, part of g_q and h in ours
      bias -= mujocoBuoyancy(mj, r);
      EXPECT_LT((M - Eigen::MatrixXd(d.B)).cwiseAbs().maxCoeff(), 1e-8) << r.name;
      EXPECT_LT((bias - Eigen::VectorXd(d.h)).cwiseAbs().maxCoeff(), 1e-8) << r.name;
    }
  }
}

TEST(MujocoModel, EndEffectorSiteMatchesOurForwardKinematics) {
  std::mt19937 rng(52);
  for (const RobotModel& r : robots()) {
    MujocoModel mj(robotToMjcf(r));
    const int site = mj_name2id(mj.model(), mjOBJ_SITE, "ee");
    ASSERT_GE(site, 0);
    RobotData d(r);
    for (int s = 0; s < 20; ++s) {
      const VecJ<double> q = test::randomConfiguration(r, rng, 2.0, 0.0);
      for (int k = 0; k < r.nq(); ++k) mj.data()->qpos[k] = q(k);
      mj_kinematics(mj.model(), mj.data());
      forwardKinematics(r, d, q);
      const Eigen::Map<const Eigen::Vector3d> p(mj.data()->site_xpos + 3 * site);
      const Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> R(mj.data()->site_xmat +
                                                                             9 * site);
      EXPECT_LT((p - d.p_E).norm(), 1e-12) << r.name;
      EXPECT_LT((R - d.R_E).norm(), 1e-12) << r.name;
    }
  }
}

TEST(MujocoModel, ForwardDynamicsUnderJointTorquesAgrees) {
  std::mt19937 rng(53);
  for (const RobotModel& r : robots()) {
    MujocoModel mj(robotToMjcf(r));
    RobotData d(r);
    for (int s = 0; s < 20; ++s) {
      const VecJ<double> q = test::randomConfiguration(r, rng, 2.0, 0.0);
      const VecJ<double> qd = test::randomVector(r.nq(), rng);
      const VecJ<double> tau = test::randomVector(r.nq(), rng, 3.0);
      for (int k = 0; k < r.nq(); ++k) {
        mj.data()->qpos[k] = q(k);
        mj.data()->qvel[k] = qd(k);
        mj.data()->ctrl[k] = tau(k);
      }
      mj_kinematics(mj.model(), mj.data());
      mj_comPos(mj.model(), mj.data());
      const Eigen::VectorXd buoyancy = mujocoBuoyancy(mj, r);
      for (int k = 0; k < r.nq(); ++k) mj.data()->qfrc_applied[k] = buoyancy(k);
      mj_forward(mj.model(), mj.data());
      computeAgentTerms(r, d, q, qd);
      const VecJ<double> qdd = d.B.llt().solve(tau - d.h);
      const Eigen::Map<const Eigen::VectorXd> qacc(mj.data()->qacc, r.nq());
      EXPECT_LT((qacc - Eigen::VectorXd(qdd)).cwiseAbs().maxCoeff(), 1e-8 * (1 + qdd.norm()))
          << r.name;
    }
  }
}

TEST(MujocoModel, GeneratorRejectsAChainEndingInAMasslessLink) {
  RobotModel r = makePlanarMobileManipulator("bad", {});
  r.links.back().mass = 0.0;
  r.links.back().inertia.setZero();
  EXPECT_THROW(robotToMjcf(r), std::invalid_argument);
}

// the buoyancy cross-check above is not vacuous: the robots with buoyancy have sites and forces
TEST(MujocoModel, BuoyantRobotsHaveACentreOfBuoyancySiteOnEveryBuoyantLink) {
  const RobotModel r = test::underwaterManipulator();
  MujocoModel mj(robotToMjcf(r));
  EXPECT_FALSE(MujocoBuoyancy(mj.model(), r, "").empty());
  EXPECT_GE(mj_name2id(mj.model(), mjOBJ_SITE, "base_cob"), 0);
  mj_forward(mj.model(), mj.data());
  // the net buoyancy on the base's vertical slide: rho g times the displaced volume of all links
  double V = 0.0;
  for (const Link& l : r.links) V += l.buoyancy_volume;
  EXPECT_NEAR(mujocoBuoyancy(mj, r)(2), 1025.0 * 9.81 * V, 1e-9);
}

TEST(MujocoModel, BadXmlReportsMujocosMessage) {
  try {
    MujocoModel mj("<mujoco><worldbody><body><joint type='nonsense'/></body></worldbody></mujoco>");
    FAIL() << "expected an error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("MuJoCo"), std::string::npos);
  }
}

}  // namespace
}  // namespace cotrans
