// The nonlinear state-constraint functions of Problem 1 (paper, Section 3) in smooth form, with
// exact derivatives:
//   1)-3) collision avoidance: A_i(q_i) n O_z = {}, C_O(x_O) n O_z = {}, A_i n A_l = {};
//   4)-5) representation singularity |theta| <= theta_bar;
//   6)    kinematic singularity |det(J_i J_i^T)| >= eps (the set Q~_i).
// Every collision pair is a pair of ellipsoids; two ellipsoids with centres a, b and shape
// matrices Sa, Sb (x in E <=> (x-c)^T S^-1 (x-c) <= 1) are disjoint iff
//   F* = max_{lambda in (0,1)} lambda (1-lambda) d^T (lambda Sa + (1-lambda) Sb)^-1 d > 1,
// d = b - a (the separating-hyperplane condition of Gilitschenski and Hanebeck, 2014). We use
// sigma = sqrt(F*) - 1, which for two spheres is (|d| - ra - rb) / (ra + rb): zero on contact,
// positive when apart. By the envelope theorem its derivative is that of the expression at the
// optimal lambda held fixed, so the AD evaluation at lambda* is exact.
#pragma once

#include <array>
#include <vector>

#include "cotrans/model/coupled.hpp"

namespace cotrans {

/// An ellipsoid in world coordinates: centre and shape matrix Sigma = R diag(beta^2) R^T.
template <class S>
struct WorldEllipsoid {
  Vec3<S> c;
  Mat3<S> Sigma;
};

/// The largest number of bounding ellipsoids of one agent.
inline constexpr int kMaxVolumes = 2 * kMaxJoints;

/// Agent i's bounding volumes A_i(q_i) in world coordinates (after forwardKinematics).
template <class S>
int agentVolumes(const RobotModel& robot, const RobotDataTpl<S>& d,
                 std::array<WorldEllipsoid<S>, kMaxVolumes>& out) {
  int count = 0;
  for (int k = 0; k < robot.nq(); ++k) {
    for (const Ellipsoid& e : robot.links[static_cast<std::size_t>(k)].volumes) {
      if (count == kMaxVolumes) return count;
      WorldEllipsoid<S>& w = out[static_cast<std::size_t>(count++)];
      w.c = d.p_link[k] + d.R_link[k] * e.center.template cast<S>();
      w.Sigma = d.R_link[k] * e.shape().template cast<S>() * d.R_link[k].transpose();
    }
  }
  return count;
}

/// The object's bounding ellipsoid C_O(x_O) in world coordinates.
template <class S>
WorldEllipsoid<S> objectVolume(const ObjectModel& obj, const Vec3<S>& p_O, const Mat3<S>& R_O) {
  WorldEllipsoid<S> w;
  w.c = p_O + R_O * obj.volume.center.template cast<S>();
  w.Sigma = R_O * obj.volume.shape().template cast<S>() * R_O.transpose();
  return w;
}

template <class S>
WorldEllipsoid<S> toWorld(const Ellipsoid& e) {
  WorldEllipsoid<S> w;
  w.c = e.center.template cast<S>();
  w.Sigma = e.shape().template cast<S>();
  return w;
}

/// lambda* maximizing the strictly concave F(lambda) = lambda (1 - lambda) d^T S(lambda)^-1 d
/// (F(0) = F(1) = 0) for the values of two ellipsoids: safeguarded Newton on F' after
/// simultaneously diagonalizing Sa and Sb.
double ellipsoidSeparationLambda(const Eigen::Vector3d& d, const Eigen::Matrix3d& Sa,
                                 const Eigen::Matrix3d& Sb);

/// sigma = sqrt(F*) - 1 > 0 iff the ellipsoids are disjoint. `lambda`: the maximizer of F;
/// computed and returned when negative on entry, else taken as given (by a caller that computed
/// it for the same values, e.g. the previous pass of a chunked AD Jacobian). Derivatives follow
/// from F at the fixed maximizer (envelope theorem).
template <class S>
S ellipsoidSeparation(const WorldEllipsoid<S>& A, const WorldEllipsoid<S>& B, double& lambda) {
  using std::sqrt;
  const Vec3<S> d = B.c - A.c;
  if (lambda < 0.0) {
    Eigen::Vector3d dv;
    Eigen::Matrix3d Sa, Sb;
    for (int r = 0; r < 3; ++r) {
      dv(r) = value(d(r));
      for (int c = 0; c < 3; ++c) {
        Sa(r, c) = value(A.Sigma(r, c));
        Sb(r, c) = value(B.Sigma(r, c));
      }
    }
    lambda = ellipsoidSeparationLambda(dv, Sa, Sb);
  }
  const double lam = lambda;
  const Mat3<S> Sl = S(lam) * A.Sigma + S(1.0 - lam) * B.Sigma;
  const S F = S(lam * (1.0 - lam)) * d.dot(Sl.llt().solve(d));
  return sqrt(F) - S(1);
}

/// sigma = sqrt(F*) - 1 > 0 iff the ellipsoids are disjoint.
template <class S>
S ellipsoidSeparation(const WorldEllipsoid<S>& A, const WorldEllipsoid<S>& B) {
  double lambda = -1.0;
  return ellipsoidSeparation<S>(A, B, lambda);
}

/// det(J_i J_i^T): zero exactly at the kinematic singularities Q_i (after computeJacobian).
template <class S>
S manipulabilityDeterminant(const RobotDataTpl<S>& d) {
  const MatTT<S> JJt = d.J * d.J.transpose();
  return JJt.determinant();
}

/// A value with its gradient w.r.t. q_i.
struct ValueGradient {
  double value = 0.0;
  VecJ<double> gradient;
};

/// Separation of agent volume `k` (in agentVolumes order) from a world ellipsoid, d/dq_i.
ValueGradient agentObstacleSeparation(const RobotModel& robot, RobotDataTpl<AD>& ad,
                                      const VecJ<double>& q, int k, const Ellipsoid& obstacle);
/// Separation of the object's volume (seen through agent i) from a world ellipsoid, d/dq_i.
ValueGradient objectObstacleSeparation(const CoupledAgentModel& model, RobotDataTpl<AD>& ad,
                                       const VecJ<double>& q, const Ellipsoid& obstacle);
/// Separation of agent volume `k` from a volume of another agent at a known pose, d/dq_i.
ValueGradient agentAgentSeparation(const RobotModel& robot, RobotDataTpl<AD>& ad,
                                   const VecJ<double>& q, int k,
                                   const WorldEllipsoid<double>& other);
/// det(J_i J_i^T) and its gradient.
ValueGradient manipulabilityDeterminantGradient(const RobotModel& robot, RobotDataTpl<AD>& ad,
                                                const VecJ<double>& q);
/// Pitch angle theta_O of the object seen through agent i (representation singularity at
/// +-pi/2), and its gradient.
ValueGradient objectPitch(const CoupledAgentModel& model, RobotDataTpl<AD>& ad,
                          const VecJ<double>& q);

}  // namespace cotrans
