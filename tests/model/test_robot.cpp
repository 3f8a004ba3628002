#include "cotrans/model/robot.hpp"

#include <cmath>

#include <gtest/gtest.h>

#include "../team_fixtures.hpp"
#include "../test_util.hpp"
#include "cotrans/model/robot_algorithms.hpp"

namespace cotrans {
namespace {

std::vector<RobotModel> allRobots() {
  const test::PaperTeam ex = test::paperTeam();
  std::vector<RobotModel> rs = ex.team.robots;
  rs.push_back(makeFloatingBaseManipulator("aerial", defaultAerialManipulatorParams()));
  rs.push_back(test::underwaterManipulator());
  return rs;
}

using test::sixJointArm;  // tests/team_fixtures.hpp: a prismatic lift, then five revolute joints

// pose of E as [p_E; rotation vector of R_E R_E0^T] around a reference, for FD of the Jacobian
Eigen::VectorXd eePose(const RobotModel& r, const VecJ<double>& q, const Eigen::Matrix3d& R0) {
  RobotData d(r);
  forwardKinematics(r, d, q);
  Eigen::VectorXd out(6);
  out.head<3>() = d.p_E;
  const Eigen::AngleAxisd aa(d.R_E * R0.transpose());
  out.tail<3>() = aa.angle() * aa.axis();
  return out;
}

TEST(Robot, PaperExampleJacobianDeterminantIsMinusL1SinA1) {
  const test::PaperTeam ex = test::paperTeam();
  std::mt19937 rng(1);
  for (const RobotModel& r : ex.team.robots) {
    RobotData d(r);
    for (int t = 0; t < 50; ++t) {
      VecJ<double> q = test::randomConfiguration(r, rng);
      q(2) = std::uniform_real_distribution<double>(-3.0, 3.0)(rng);  // beyond the limits too
      q(3) = std::uniform_real_distribution<double>(-3.0, 3.0)(rng);
      forwardKinematics(r, d, q);
      computeJacobian(r, d);
      ASSERT_EQ(d.J.rows(), 4);
      EXPECT_NEAR(d.J.determinant(), -PlanarMobileManipulatorParams{}.l1 * std::sin(q(2)), 1e-12);
    }
  }
}

TEST(Robot, JacobianMatchesFiniteDifferenceOfForwardKinematics) {
  std::mt19937 rng(2);
  for (const RobotModel& r : allRobots()) {
    RobotData d(r);
    for (int t = 0; t < 10; ++t) {
      const VecJ<double> q = test::randomConfiguration(r, rng);
      forwardKinematics(r, d, q);
      computeJacobian(r, d);
      const Eigen::Matrix3d R0 = d.R_E;
      const Eigen::MatrixXd fd = test::finiteDifference<VecJ<double>>(
          [&](const VecJ<double>& x) { return eePose(r, x, R0); }, q);
      EXPECT_TRUE(test::nearRelative(Eigen::MatrixXd(d.J6), fd, 1e-6)) << r.name;
    }
  }
}

// eq. (diff_kinematics): J_i = [I, -S(R_B k_p) J_B, R_B dk_p/dalpha; 0, J_B, R_B J_A]
TEST(Robot, FloatingBaseJacobianIsThePapersFormula) {
  const RobotModel r = makeFloatingBaseManipulator("aerial", defaultAerialManipulatorParams());
  std::mt19937 rng(3);
  RobotData d(r);
  for (int t = 0; t < 20; ++t) {
    const VecJ<double> q = test::randomConfiguration(r, rng);
    forwardKinematics(r, d, q);
    computeJacobian(r, d);
    const Vec3<double> eta = q.segment<3>(3);
    const Eigen::Matrix3d R_B = rotationFromEulerXYZ<double>(eta);
    const Eigen::Vector3d kp_W = d.p_E - q.head<3>();  // R_B k_p(alpha)
    const Eigen::Matrix3d J_B = eulerRateJacobian<double>(eta);
    EXPECT_TRUE(test::nearRelative(d.J6.block(0, 0, 3, 3), Eigen::Matrix3d::Identity(), 1e-12));
    EXPECT_TRUE(test::nearRelative(d.J6.block(0, 3, 3, 3), -skew<double>(kp_W) * J_B, 1e-12));
    EXPECT_TRUE(test::nearRelative(d.J6.block(3, 0, 3, 3), Eigen::Matrix3d::Zero(), 1e-12));
    EXPECT_TRUE(test::nearRelative(d.J6.block(3, 3, 3, 3), J_B, 1e-12));
    // arm columns: R_B times the arm's own Jacobian in the base frame
    const int na = r.nq() - 6;
    RobotModel arm_only = r;  // same chain with the base frozen at identity pose
    VecJ<double> q0 = q;
    q0.head<6>().setZero();
    RobotData d0(arm_only);
    forwardKinematics(arm_only, d0, q0);
    computeJacobian(arm_only, d0);
    EXPECT_TRUE(test::nearRelative(d.J6.block(0, 6, 3, na), R_B * d0.J6.block(0, 6, 3, na), 1e-12));
    EXPECT_TRUE(test::nearRelative(d.J6.block(3, 6, 3, na), R_B * d0.J6.block(3, 6, 3, na), 1e-12));
  }
}

TEST(Robot, MassMatrixIsSymmetricPositiveDefinite) {
  std::mt19937 rng(4);
  for (const RobotModel& r : allRobots()) {
    RobotData d(r);
    for (int t = 0; t < 50; ++t) {
      forwardKinematics(r, d, test::randomConfiguration(r, rng));
      computeMassMatrix(r, d);
      const Eigen::MatrixXd B = d.B;
      EXPECT_LT((B - B.transpose()).norm(), 1e-12 * B.norm());
      EXPECT_GT(Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(B).eigenvalues().minCoeff(), 0.0);
    }
  }
}

// three independent algorithms for B: composite rigid bodies (the one in use), recursive
// Newton-Euler columns and centre-of-mass Jacobians
TEST(Robot, CompositeRigidBodyMassMatrixEqualsRneaColumnsAndTheJacobianSum) {
  std::mt19937 rng(9);
  for (const RobotModel& r : allRobots()) {
    RobotData d(r);
    for (int t = 0; t < 20; ++t) {
      forwardKinematics(r, d, test::randomConfiguration(r, rng));
      computeMassMatrix(r, d);
      const MatJJ<double> B = d.B;
      computeMassMatrixRnea(r, d);
      EXPECT_TRUE(test::nearRelative(Eigen::MatrixXd(B), Eigen::MatrixXd(d.B), 1e-12)) << r.name;
      computeMassMatrixFromJacobians(r, d);
      EXPECT_TRUE(test::nearRelative(Eigen::MatrixXd(B), Eigen::MatrixXd(d.B), 1e-12)) << r.name;
    }
  }
}

TEST(Robot, BdotMinusTwoNIsSkewSymmetric) {
  std::mt19937 rng(5);
  for (const RobotModel& r : allRobots()) {
    RobotData d(r);
    RobotDataTpl<AD> ad(r);
    for (int t = 0; t < 20; ++t) {
      const VecJ<double> q = test::randomConfiguration(r, rng);
      const VecJ<double> qd = test::randomVector(r.nq(), rng);
      MatJJ<double> N;
      coriolisMatrix(r, ad, q, qd, N);
      // dB/dt along qd by central differences (independent of the AD inside coriolisMatrix)
      const double h = 1e-6;
      forwardKinematics(r, d, VecJ<double>(q + h * qd));
      computeMassMatrix(r, d);
      const MatJJ<double> Bp = d.B;
      forwardKinematics(r, d, VecJ<double>(q - h * qd));
      computeMassMatrix(r, d);
      const MatJJ<double> Bdot = (Bp - d.B) / (2 * h);
      const MatJJ<double> K = Bdot - 2.0 * N;
      EXPECT_LT((K + K.transpose()).norm(), 1e-7 * (1.0 + Bdot.norm())) << r.name;
    }
  }
}

TEST(Robot, RecursiveBiasEqualsChristoffelCoriolisPlusGravity) {
  std::mt19937 rng(6);
  for (const RobotModel& r : allRobots()) {
    RobotData d(r);
    RobotDataTpl<AD> ad(r);
    for (int t = 0; t < 20; ++t) {
      const VecJ<double> q = test::randomConfiguration(r, rng);
      const VecJ<double> qd = test::randomVector(r.nq(), rng);
      computeAgentTerms(r, d, q, qd);
      MatJJ<double> N;
      coriolisMatrix(r, ad, q, qd, N);
      EXPECT_TRUE(test::nearRelative(Eigen::VectorXd(d.h), Eigen::VectorXd(N * qd + d.g_q), 1e-10));
      // inverse dynamics with acceleration: tau = B qdd + h
      const VecJ<double> qdd = test::randomVector(r.nq(), rng);
      forwardKinematics(r, d, q);
      rnea(r, d, qd, qdd);
      EXPECT_TRUE(
          test::nearRelative(Eigen::VectorXd(d.tau), Eigen::VectorXd(d.B * qdd + d.h), 1e-10));
    }
  }
}

TEST(Robot, JdotQdotMatchesFiniteDifference) {
  std::mt19937 rng(7);
  for (const RobotModel& r : allRobots()) {
    RobotData d(r);
    for (int t = 0; t < 10; ++t) {
      const VecJ<double> q = test::randomConfiguration(r, rng);
      const VecJ<double> qd = test::randomVector(r.nq(), rng);
      computeAgentTerms(r, d, q, qd);
      const Eigen::VectorXd jdqd = d.Jdot_qdot6;
      auto J6qd = [&](double s) {
        RobotData e(r);
        forwardKinematics(r, e, VecJ<double>(q + s * qd));
        computeJacobian(r, e);
        return Eigen::VectorXd(e.J6 * qd);
      };
      const double h = 1e-6;
      const Eigen::VectorXd fd = (J6qd(h) - J6qd(-h)) / (2 * h);
      EXPECT_TRUE(test::nearRelative(jdqd, fd, 1e-6)) << r.name;
    }
  }
}

// d/dt J6 against central differences of J6 along qd (every column, not only Jdot qd), for the
// paper's robots, the aerial manipulator and the 6-joint arm of the chain fixture
TEST(Robot, JacobianDotMatchesFiniteDifference) {
  std::mt19937 rng(17);
  std::vector<RobotModel> robots = allRobots();
  robots.push_back(sixJointArm());
  for (const RobotModel& r : robots) {
    RobotData d(r);
    for (int t = 0; t < 10; ++t) {
      const VecJ<double> q = test::randomConfiguration(r, rng);
      const VecJ<double> qd = test::randomVector(r.nq(), rng);
      forwardKinematics(r, d, q);
      computeJacobian(r, d);
      Mat6J<double> Jdot6;
      computeJacobianDot(r, d, qd, Jdot6);
      auto J6at = [&](double s) {
        RobotData e(r);
        forwardKinematics(r, e, VecJ<double>(q + s * qd));
        computeJacobian(r, e);
        return Eigen::MatrixXd(e.J6);
      };
      const double h = 1e-6;
      const Eigen::MatrixXd fd = (J6at(h) - J6at(-h)) / (2 * h);
      EXPECT_LT((Eigen::MatrixXd(Jdot6) - fd).cwiseAbs().maxCoeff(), 1e-7 * (1.0 + fd.norm()))
          << r.name;
      computeAgentTerms(r, d, q, qd);
      EXPECT_TRUE(
          test::nearRelative(Eigen::VectorXd(Jdot6 * qd), Eigen::VectorXd(d.Jdot_qdot6), 1e-10))
          << r.name;
    }
  }
}

// Problem 1's joint inputs: tau = J^T u (+ tau_bar) and tau_dot, the time derivative of J^T u
// along a motion whose input ramps from u_prev to u over h, by central differences
TEST(Robot, JointInputsAreTheTorqueAndItsRate) {
  std::mt19937 rng(18);
  for (const RobotModel& r : allRobots()) {
    RobotData d(r);
    for (int t = 0; t < 5; ++t) {
      const VecJ<double> q = test::randomConfiguration(r, rng);
      const VecJ<double> qd = test::randomVector(r.nq(), rng);
      const VecT<double> u = test::randomVector(r.m(), rng);
      const VecT<double> u_prev = test::randomVector(r.m(), rng);
      const double h = 0.1;
      computeAgentTerms(r, d, q, qd);
      VecJ<double> tau, tau_dot;
      jointInputs(r, d, q, qd, u, u_prev, h, tau, tau_dot);
      VecJ<double> expect = d.J.transpose() * u;
      if (r.nq() > r.m()) expect += nullSpaceTorque(r, d, q, qd);
      EXPECT_TRUE(test::nearRelative(Eigen::VectorXd(tau), Eigen::VectorXd(expect), 1e-12));
      auto JTu = [&](double s) {
        RobotData e(r);
        forwardKinematics(r, e, VecJ<double>(q + s * qd));
        computeJacobian(r, e);
        const VecT<double> us = u + (s / h) * (u - u_prev);
        return Eigen::VectorXd(e.J.transpose() * us);
      };
      const double e = 1e-6;
      const Eigen::VectorXd fd = (JTu(e) - JTu(-e)) / (2 * e);
      EXPECT_TRUE(test::nearRelative(Eigen::VectorXd(tau_dot), fd, 1e-6)) << r.name;
    }
  }
}

// eq. (manipulator task space dynamics): with tau = J^T u and no grasp force the end-effector
// obeys M_i vdot + C_i v + g_i = u_i.
TEST(Robot, TaskSpaceDynamicsHoldUnderTauEqualsJTransposeU) {
  std::mt19937 rng(8);
  for (const RobotModel& r : allRobots()) {
    RobotData d(r);
    for (int t = 0; t < 20; ++t) {
      const VecJ<double> q = test::randomConfiguration(r, rng);
      const VecJ<double> qd = test::randomVector(r.nq(), rng);
      computeAgentTerms(r, d, q, qd);
      const VecT<double> u = test::randomVector(r.m(), rng, 5.0).head(r.m());
      const VecJ<double> tau = jointTorque(d, u);
      const VecJ<double> qdd = d.B.llt().solve(tau - d.h);
      const VecT<double> vdot = d.J * qdd + d.Jdot_qdot;
      EXPECT_TRUE(
          test::nearRelative(Eigen::VectorXd(d.M * vdot + d.Cv + d.g), Eigen::VectorXd(u), 1e-9))
          << r.name;
      const MatTT<double> M = d.M;
      EXPECT_LT((M - M.transpose()).norm(), 1e-9 * M.norm());
    }
  }
}

TEST(Robot, ValidateNamesTheBadField) {
  RobotModel r = makePlanarMobileManipulator("bad", {});
  r.joints[2].axis = Eigen::Vector3d(1, 1, 0);
  try {
    r.validate();
    FAIL() << "expected an error";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("joints[2] (a1).axis"), std::string::npos) << e.what();
  }
  RobotModel s = makePlanarMobileManipulator("bad", {});
  s.task = {TaskComponent::kVx, TaskComponent::kVy, TaskComponent::kVz};  // omits omega_x
  EXPECT_THROW(s.validate(), std::invalid_argument);
  RobotModel t = makePlanarMobileManipulator("bad", {});
  t.links[3].mass = -1.0;
  EXPECT_THROW(t.validate(), std::invalid_argument);
  RobotModel u = test::underwaterManipulator();
  u.links[6].buoyancy_volume = -0.1;
  try {
    u.validate();
    FAIL() << "expected an error";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("links[6] (arm_link1).buoyancy_volume"), std::string::npos)
        << e.what();
  }
  RobotModel w = test::underwaterManipulator();
  w.fluid_density = std::nan("");
  EXPECT_THROW(w.validate(), std::invalid_argument);
}

// buoyancy (docs/model.md, "Buoyancy"): g_q with buoyancy is the gradient of the potential
// energy of weight and buoyancy, by central finite differences
TEST(Robot, GravityWithBuoyancyIsTheGradientOfThePotentialEnergy) {
  std::mt19937 rng(7);
  for (const RobotModel& r : {test::underwaterManipulator(), test::withBuoyancy(sixJointArm(3))}) {
    RobotData d(r);
    for (int t = 0; t < 20; ++t) {
      const VecJ<double> q = test::randomConfiguration(r, rng);
      computeAgentTerms(r, d, q, VecJ<double>(VecJ<double>::Zero(r.nq())));
      const VecJ<double> g_q = d.g_q;
      VecJ<double> fd(r.nq());
      const double eps = 1e-6;
      for (int k = 0; k < r.nq(); ++k) {
        VecJ<double> qp = q, qm = q;
        qp(k) += eps;
        qm(k) -= eps;
        forwardKinematics(r, d, qp);
        const double ep = potentialEnergy(r, d);
        forwardKinematics(r, d, qm);
        fd(k) = (ep - potentialEnergy(r, d)) / (2.0 * eps);
      }
      EXPECT_LT((fd - g_q).cwiseAbs().maxCoeff(), 1e-6) << r.name;
    }
  }
}

// a link whose buoyant mass equals its mass, at its centre of mass, weighs nothing in the
// fluid; the buoyancy of a centre above the centre of mass rights a tilted vehicle
TEST(Robot, NeutralBuoyancyCancelsGravityAndAHighCentreRights) {
  FloatingBaseManipulatorParams p;  // no arm: the base alone
  p.base_buoyancy_volume = p.base_mass / 1025.0;
  RobotModel r = makeFloatingBaseManipulator("rov", p);
  r.fluid_density = 1025.0;
  RobotData d(r);
  VecJ<double> q = VecJ<double>::Zero(r.nq());
  q(3) = 0.3;  // rolled
  const VecJ<double> zero = VecJ<double>::Zero(r.nq());
  computeAgentTerms(r, d, q, zero);
  EXPECT_LT(d.g_q.cwiseAbs().maxCoeff(), 1e-12);
  r.links.back().buoyancy_center = Eigen::Vector3d(0, 0, 0.05);
  computeAgentTerms(r, d, q, zero);
  EXPECT_LT(d.g_q.head<3>().cwiseAbs().maxCoeff(), 1e-12);  // no net force
  // the restoring moment about the roll axis: g_q = dV/dphi > 0 pulls phi back (tau = -g_q)
  EXPECT_NEAR(d.g_q(3), p.base_mass * 9.81 * 0.05 * std::sin(0.3), 1e-9);
}

}  // namespace
}  // namespace cotrans
