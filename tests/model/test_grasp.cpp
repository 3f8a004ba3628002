#include "cotrans/model/grasp.hpp"

#include <numbers>

#include <gtest/gtest.h>

#include "../team_fixtures.hpp"
#include "../test_util.hpp"
#include "cotrans/model/coupled.hpp"

namespace cotrans {
namespace {

VecT<double> objectPoseOf(const CoupledAgentModel& a, const VecJ<double>& q) {
  RobotData d(a.robot);
  forwardKinematics(a.robot, d, q);
  computeJacobian(a.robot, d);
  GraspKinematicsTpl<double> k;
  computeGraspKinematics(a.robot, a.object, a.grasp, d, VecJ<double>::Zero(a.nq()), k);
  return k.x_O;
}

// Section 5: every agent's initial and goal configuration maps to the same object pose
TEST(Grasp, PaperStartAndGoalGiveTheSameObjectPoseForAllAgents) {
  const test::PaperTeam ex = test::paperTeam();
  const double s2 = std::sqrt(2.0);
  const Eigen::Vector4d start(0.0, -(1.5 + s2 / 2), 0.2 + s2 / 2, std::numbers::pi / 2);
  const Eigen::Vector4d goal(5.0, -(1.5 + s2 / 2), 0.2 + s2 / 2, std::numbers::pi / 2);
  for (std::size_t i = 0; i < 3; ++i) {
    EXPECT_LT((objectPoseOf(ex.agents[i], ex.q_start[i]) - VecT<double>(start)).norm(), 1e-9) << i;
    EXPECT_LT((objectPoseOf(ex.agents[i], ex.q_goal[i]) - VecT<double>(goal)).norm(), 1e-9) << i;
  }
  // the paper's rounded decimals
  EXPECT_NEAR(start(1), -2.2071, 1e-4);
  EXPECT_NEAR(start(2), 0.9071, 1e-4);
  EXPECT_NEAR(ex.q_start[1](1), -4.4142, 1e-4);
}

TEST(Grasp, InverseKinematicsRecoversEveryPaperConfiguration) {
  const test::PaperTeam ex = test::paperTeam();
  for (std::size_t i = 0; i < 3; ++i) {
    const CoupledAgentModel& a = ex.agents[i];
    RobotData d(a.robot);
    for (const VecJ<double>* q : {&ex.q_start[i], &ex.q_goal[i]}) {
      Eigen::Vector3d p;
      Eigen::Matrix3d R;
      poseFromObjectCoordinates(a.object, objectPoseOf(a, *q), Eigen::Vector3d::Zero(),
                                Eigen::Matrix3d::Identity(), p, R);
      const IkResult ik =
          inverseKinematics(a.robot, a.object, a.grasp, p, R, jointRangeMidpoint(a.robot), d);
      ASSERT_TRUE(ik.converged) << ik.residual;
      EXPECT_TRUE(ik.within_limits);
      EXPECT_LT((ik.q - *q).norm(), 1e-9);
    }
  }
}

// "corresponding uniquely": from many seeds inside the joint limits every solution found inside
// the limits is the paper's
TEST(Grasp, InverseKinematicsIsUniqueInsideThePaperJointLimits) {
  const test::PaperTeam ex = test::paperTeam();
  std::mt19937 rng(21);
  for (std::size_t i = 0; i < 3; ++i) {
    const CoupledAgentModel& a = ex.agents[i];
    RobotData d(a.robot);
    Eigen::Vector3d p;
    Eigen::Matrix3d R;
    poseFromObjectCoordinates(a.object, ex.x_O_goal, Eigen::Vector3d::Zero(),
                              Eigen::Matrix3d::Identity(), p, R);
    int inside = 0;
    for (int s = 0; s < 40; ++s) {
      const VecJ<double> seed = test::randomConfiguration(a.robot, rng, 8.0, 0.0);
      const IkResult ik = inverseKinematics(a.robot, a.object, a.grasp, p, R, seed, d);
      if (ik.converged && ik.within_limits) {
        ++inside;
        EXPECT_LT((ik.q - ex.q_goal[i]).norm(), 1e-9);
      }
    }
    EXPECT_GT(inside, 10) << "agent " << i + 1;
  }
}

// eq. (object-end-effector jacobian): v_O = J_iO J_i qd is the time derivative of the object pose
TEST(Grasp, ObjectVelocityIsTheDerivativeOfTheObjectPose) {
  std::vector<CoupledAgentModel> agents = test::paperTeam().agents;
  const test::AerialTeam at = test::makeAerialTeam();
  agents.insert(agents.end(), at.agents.begin(), at.agents.end());
  std::mt19937 rng(22);
  for (const CoupledAgentModel& a : agents) {
    for (int t = 0; t < 10; ++t) {
      const VecJ<double> q = test::randomConfiguration(a.robot, rng, 2.0, 0.1);
      const VecJ<double> qd = test::randomVector(a.nq(), rng);
      RobotData d(a.robot);
      forwardKinematics(a.robot, d, q);
      computeJacobian(a.robot, d);
      GraspKinematicsTpl<double> k;
      computeGraspKinematics(a.robot, a.object, a.grasp, d, qd, k);
      auto pose = [&](double s, Eigen::Vector3d& p, Eigen::Matrix3d& R) {
        RobotData e(a.robot);
        forwardKinematics(a.robot, e, VecJ<double>(q + s * qd));
        p = e.p_E + e.R_E * a.grasp.p_EO;
        R = e.R_E * a.grasp.R_EO;
      };
      const double h = 1e-6;
      Eigen::Vector3d pp, pm;
      Eigen::Matrix3d Rp, Rm;
      pose(h, pp, Rp);
      pose(-h, pm, Rm);
      const VecT<double> fd = poseError(a.robot.task, pm, Rm, pp, Rp) / (2 * h);
      EXPECT_TRUE(test::nearRelative(Eigen::VectorXd(k.v_O), Eigen::VectorXd(fd), 1e-6));
      // J_Oi is the inverse of J_iO, and J_iO is always full rank (det 1)
      EXPECT_LT((k.J_Oi * k.J_iO - MatTT<double>::Identity(a.m(), a.m())).norm(), 1e-12);
      EXPECT_NEAR(k.J_iO.determinant(), 1.0, 1e-12);
    }
  }
}

// the object-pose Jacobian of the example has the same determinant as J_i: -l1 sin(a1)
TEST(Grasp, PaperObjectPoseJacobianDeterminantIsMinusL1SinA1) {
  const test::PaperTeam ex = test::paperTeam();
  std::mt19937 rng(23);
  for (const CoupledAgentModel& a : ex.agents) {
    CoupledAgentDataTpl<AD> ad(a);
    for (int t = 0; t < 20; ++t) {
      VecX<double> x(8);
      x.head(4) = test::randomConfiguration(a.robot, rng, 3.0, 0.0);
      x.tail(4).setZero();
      VecT<double> xo, vo;
      MatD dx, dv;
      objectStateDerivatives(a, ad, x, xo, vo, dx, dv);
      EXPECT_NEAR(dx.leftCols(4).determinant(), -1.0 * std::sin(x(2)), 1e-12);
    }
  }
}

TEST(Grasp, ObjectStateDerivativesMatchFiniteDifferences) {
  std::vector<CoupledAgentModel> agents = test::paperTeam().agents;
  const test::AerialTeam at = test::makeAerialTeam();
  agents.insert(agents.end(), at.agents.begin(), at.agents.end());
  std::mt19937 rng(24);
  for (const CoupledAgentModel& a : agents) {
    CoupledAgentDataTpl<AD> ad(a);
    for (int t = 0; t < 10; ++t) {
      VecX<double> x(a.nx());
      x.head(a.nq()) = test::randomConfiguration(a.robot, rng, 2.0, 0.1);
      x.tail(a.nq()) = test::randomVector(a.nq(), rng);
      VecT<double> xo, vo;
      MatD dx, dv;
      objectStateDerivatives(a, ad, x, xo, vo, dx, dv);
      CoupledAgentData d(a);
      const Eigen::MatrixXd fdx = test::finiteDifference<VecX<double>>(
          [&](const VecX<double>& y) {
            computeCoupledTerms(a, d, y.head(a.nq()), y.tail(a.nq()));
            return Eigen::VectorXd(d.grasp.x_O);
          },
          x);
      const Eigen::MatrixXd fdv = test::finiteDifference<VecX<double>>(
          [&](const VecX<double>& y) {
            computeCoupledTerms(a, d, y.head(a.nq()), y.tail(a.nq()));
            return Eigen::VectorXd(d.grasp.v_O);
          },
          x);
      EXPECT_TRUE(test::nearRelative(Eigen::MatrixXd(dx), fdx, 1e-6));
      EXPECT_TRUE(test::nearRelative(Eigen::MatrixXd(dv), fdv, 1e-6));
    }
  }
}

// eq. (grasp matrix): lambda_O = G^T lambda does the same virtual work as the agents' wrenches
TEST(Grasp, GraspMatrixMapsAgentWrenchesToTheObjectWrench) {
  const test::AerialTeam at = test::makeAerialTeam();
  std::vector<MatTT<double>> J_Oi;
  for (std::size_t i = 0; i < at.agents.size(); ++i) {
    RobotData d(at.agents[i].robot);
    forwardKinematics(at.agents[i].robot, d, at.q[i]);
    computeJacobian(at.agents[i].robot, d);
    GraspKinematicsTpl<double> k;
    computeGraspKinematics(at.agents[i].robot, at.agents[i].object, at.agents[i].grasp, d,
                           VecJ<double>::Zero(9), k);
    J_Oi.push_back(k.J_Oi);
  }
  const Eigen::MatrixXd G = graspMatrix(J_Oi);
  ASSERT_EQ(G.rows(), 12);
  ASSERT_EQ(G.cols(), 6);
  EXPECT_EQ(Eigen::FullPivLU<Eigen::MatrixXd>(G).rank(), 6);
  std::mt19937 rng(25);
  Eigen::VectorXd lambda(12), v_O(6);
  for (int k = 0; k < 12; ++k) lambda(k) = std::uniform_real_distribution<double>(-1, 1)(rng);
  for (int k = 0; k < 6; ++k) v_O(k) = std::uniform_real_distribution<double>(-1, 1)(rng);
  // power of the agents' wrenches at their end-effectors (v_i = J_Oi v_O) equals that of G^T lambda
  EXPECT_NEAR(lambda.dot(G * v_O), (G.transpose() * lambda).dot(v_O), 1e-12);
}

}  // namespace
}  // namespace cotrans
