#include "cotrans/model/object.hpp"

#include <gtest/gtest.h>

#include "../team_fixtures.hpp"
#include "../test_util.hpp"

namespace cotrans {
namespace {

// eq. (object dynamics_1) and the paper's J_B: omega = J_r(eta) eta_dot for x-y-z Euler angles
TEST(Object, RepresentationJacobianMapsEulerRatesToAngularVelocity) {
  std::mt19937 rng(61);
  std::uniform_real_distribution<double> u(-1.4, 1.4);
  for (int t = 0; t < 50; ++t) {
    const Vec3<double> eta(2 * u(rng), u(rng), 2 * u(rng));
    const Vec3<double> eta_dot(u(rng), u(rng), u(rng));
    const double h = 1e-6;
    const Eigen::Matrix3d Rp = rotationFromEulerXYZ<double>(Vec3<double>(eta + h * eta_dot));
    const Eigen::Matrix3d Rm = rotationFromEulerXYZ<double>(Vec3<double>(eta - h * eta_dot));
    const Eigen::AngleAxisd aa(Rp * Rm.transpose());
    const Eigen::Vector3d w_fd = aa.angle() * aa.axis() / (2 * h);
    EXPECT_TRUE(
        test::nearRelative(Eigen::Vector3d(eulerRateJacobian<double>(eta) * eta_dot), w_fd, 1e-7));
    // singular exactly at theta = +-pi/2
    EXPECT_NEAR(eulerRateJacobian<double>(eta).determinant(), std::cos(eta(1)), 1e-12);
  }
  ObjectModel obj;
  obj.task = test::makeAerialTeam().team.object.task;
  const Vec3<double> eta(0.3, -0.2, 0.5);
  const MatTT<double> J = objectRepresentationJacobian<double>(obj, eta);
  EXPECT_TRUE(test::nearRelative(Eigen::MatrixXd(J.bottomRightCorner(3, 3)),
                                 eulerRateJacobian<double>(eta), 0.0));
  EXPECT_TRUE(
      test::nearRelative(Eigen::MatrixXd(J.topLeftCorner(3, 3)), Eigen::Matrix3d::Identity(), 0.0));
}

TEST(Object, EulerAnglesRoundTrip) {
  std::mt19937 rng(62);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int t = 0; t < 50; ++t) {
    const Vec3<double> eta(3.0 * u(rng), 1.5 * u(rng), 3.0 * u(rng));
    EXPECT_LT((eulerXYZFromRotation<double>(rotationFromEulerXYZ<double>(eta)) - eta).norm(),
              1e-12);
  }
}

// eq. (object dynamics_2): lambda_O = M_O vdot + C_O v + g_O is Newton-Euler about the COM
TEST(Object, NewtonEulerTermsInWorldCoordinates) {
  const ObjectModel obj = test::makeAerialTeam().team.object;
  const Eigen::Matrix3d R = rotationFromEulerXYZ<double>(Vec3<double>(0.4, -0.3, 1.1));
  VecT<double> v(6);
  v << 0.1, -0.2, 0.3, 0.5, -0.7, 0.2;
  const MatTT<double> M = objectInertia<double>(obj, R);
  EXPECT_TRUE(test::nearRelative(Eigen::MatrixXd(M), Eigen::MatrixXd(M.transpose()), 1e-15));
  EXPECT_GT(Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(M).eigenvalues().minCoeff(), 0.0);
  EXPECT_TRUE(test::nearRelative(Eigen::MatrixXd(M.topLeftCorner(3, 3)),
                                 Eigen::Matrix3d::Identity() * obj.mass, 0.0));
  const Eigen::Vector3d w = v.tail<3>();
  const Eigen::Matrix3d I_W = R * obj.inertia * R.transpose();
  const VecT<double> b = objectBias<double>(obj, R, v);
  EXPECT_TRUE(
      test::nearRelative(Eigen::VectorXd(b.tail(3)), Eigen::Vector3d(w.cross(I_W * w)), 1e-14));
  EXPECT_EQ(b.head(3).norm(), 0.0);
  const VecT<double> g = objectGravity<double>(obj);
  EXPECT_NEAR(g(2), obj.mass * 9.81, 1e-12);
  // rotational kinetic energy is frame-independent: 1/2 w^T I_W w = 1/2 w_b^T I_b w_b
  const Eigen::Vector3d wb = R.transpose() * w;
  EXPECT_NEAR(w.dot(I_W * w), wb.dot(obj.inertia * wb), 1e-14);
}

// in the paper's planar task space the object's gyroscopic term vanishes and M_O is constant
TEST(Object, PlanarTaskSpaceBlocks) {
  const test::PaperTeam ex = test::paperTeam();
  const ObjectModel& obj = ex.team.object;
  for (double phi : {0.0, 0.7, 1.5708, 2.5}) {
    const Eigen::Matrix3d R = axisAngle<double>(Eigen::Vector3d::UnitX(), phi);
    const MatTT<double> M = objectInertia<double>(obj, R);
    EXPECT_NEAR(M(3, 3), obj.inertia(0, 0), 1e-15);
    EXPECT_EQ(objectBias<double>(obj, R, VecT<double>(Eigen::Vector4d(0.1, 0.2, 0.3, 0.9))).norm(),
              0.0);
  }
}

TEST(Object, ValidateNamesTheField) {
  ObjectModel obj = test::paperTeam().team.object;
  obj.inertia(0, 0) = -1.0;
  try {
    obj.validate();
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("inertia"), std::string::npos);
  }
  obj = test::paperTeam().team.object;
  obj.volume.semi_axes.x() = 0.0;
  EXPECT_THROW(obj.validate(), std::invalid_argument);
}

}  // namespace
}  // namespace cotrans
