// Rotations, x-y-z Euler angles and small helpers, templated on the scalar type.
//
// Conventions (paper, Section 2 "Notation and Preliminaries"): eta = [phi, theta, psi] are x-y-z
// Euler angles, R(eta) = R_x(phi) R_y(theta) R_z(psi); S(a) b = a x b.
#pragma once

#include <cmath>
#include <numbers>

#include "cotrans/common/types.hpp"

namespace cotrans {

/// Skew-symmetric matrix S(a) with S(a) b = a x b.
template <class S>
Mat3<S> skew(const Vec3<S>& a) {
  Mat3<S> m;
  m << S(0), -a.z(), a.y(), a.z(), S(0), -a.x(), -a.y(), a.x(), S(0);
  return m;
}

/// Rotation by `angle` about the unit axis `axis` (Rodrigues' formula).
template <class S>
Mat3<S> axisAngle(const Eigen::Vector3d& axis, const S& angle) {
  using std::cos;
  using std::sin;
  const S c = cos(angle);
  const S s = sin(angle);
  const Mat3<S> k = skew<S>(axis.cast<S>());
  return Mat3<S>::Identity() + s * k + (S(1) - c) * (k * k);
}

/// R_x(phi) R_y(theta) R_z(psi).
template <class S>
Mat3<S> rotationFromEulerXYZ(const Vec3<S>& eta) {
  return axisAngle<S>(Eigen::Vector3d::UnitX(), eta(0)) *
         axisAngle<S>(Eigen::Vector3d::UnitY(), eta(1)) *
         axisAngle<S>(Eigen::Vector3d::UnitZ(), eta(2));
}

/// x-y-z Euler angles of R, theta in [-pi/2, pi/2], phi and psi in (-pi, pi].
template <class S>
Vec3<S> eulerXYZFromRotation(const Mat3<S>& R) {
  using std::asin;
  using std::atan2;
  S s = R(0, 2);
  if (value(s) > 1.0) s = S(1);
  if (value(s) < -1.0) s = S(-1);
  return Vec3<S>(atan2(-R(1, 2), R(2, 2)), asin(s), atan2(-R(0, 1), R(0, 0)));
}

/// Representation Jacobian J_r(eta) with omega = J_r(eta) eta_dot (paper, J_B and J_{O_r,theta}).
template <class S>
Mat3<S> eulerRateJacobian(const Vec3<S>& eta) {
  using std::cos;
  using std::sin;
  const S cphi = cos(eta(0)), sphi = sin(eta(0));
  const S cth = cos(eta(1)), sth = sin(eta(1));
  Mat3<S> J;
  J << S(1), S(0), sth, S(0), cphi, -cth * sphi, S(0), sphi, cth * cphi;
  return J;
}

/// Angle wrapped to (-pi, pi].
inline double wrapAngle(double a) {
  constexpr double kTwoPi = 2.0 * std::numbers::pi;
  double w = std::fmod(a + std::numbers::pi, kTwoPi);
  if (w <= 0.0) w += kTwoPi;
  return w - std::numbers::pi;
}

/// Seeds x (dim k) as the independent variables at derivative offset `offset` of a vector of
/// AD scalars carrying `total` directions.
template <class VecAD, class VecD>
void seedAD(VecAD& out, const VecD& x, int offset, int total) {
  for (int k = 0; k < x.size(); ++k) {
    out(k).value() = x(k);
    out(k).derivatives() = ADDer::Unit(total, offset + k);
  }
}

/// Seeds x as the independent variables of one pass of a forward-mode scalar with N fixed
/// directions (ADC with N = kChunk, Dual<N>): entry first + j carries direction j (0 <= j < N),
/// every other entry is a constant.
template <int N, class VecS, class VecD>
void seedPass(VecS& out, const VecD& x, int first) {
  for (int k = 0; k < x.size(); ++k) {
    out(k).value() = x(k);
    out(k).derivatives().setZero();
    const int j = k - first;
    if (j >= 0 && j < N) out(k).derivatives()(j) = 1.0;
  }
}

/// One chunked-AD pass (ADC scalars): seedPass with kChunk directions.
template <class VecADC, class VecD>
void seedChunk(VecADC& out, const VecD& x, int first) {
  seedPass<kChunk>(out, x, first);
}

/// Copies values of an AD vector into `val` and its derivatives into the rows of `jac`.
template <class VecAD, class VecD, class MatDer>
void unpackAD(const VecAD& in, int total, VecD& val, MatDer& jac) {
  val.resize(in.size());
  jac.resize(in.size(), total);
  for (int k = 0; k < in.size(); ++k) {
    val(k) = in(k).value();
    if (in(k).derivatives().size() == total) {
      jac.row(k) = in(k).derivatives().transpose();
    } else {
      jac.row(k).setZero();  // a constant: AutoDiff leaves its derivative vector empty
    }
  }
}

}  // namespace cotrans
