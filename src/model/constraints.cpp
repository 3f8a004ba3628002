#include "cotrans/model/constraints.hpp"

#include <cmath>

#include <Eigen/Eigenvalues>

namespace cotrans {

namespace {

ValueGradient fromAD(const AD& s, int n) {
  ValueGradient vg;
  vg.value = s.value();
  vg.gradient = s.derivatives().size() == n ? VecJ<double>(s.derivatives()) : VecJ<double>::Zero(n);
  return vg;
}

}  // namespace

double ellipsoidSeparationLambda(const Eigen::Vector3d& d, const Eigen::Matrix3d& Sa,
                                 const Eigen::Matrix3d& Sb) {
  // F(lambda) = lambda (1 - lambda) phi(lambda), phi = d^T S^-1 d, S = lambda Sa + (1-lambda) Sb.
  // With D = Sa - Sb, y = S^-1 d, w = S^-1 D y:
  //   phi' = -y^T D y,  phi'' = 2 (D y)^T w,
  //   F' = (1 - 2 lambda) phi + lambda (1 - lambda) phi',
  //   F'' = -2 phi + 2 (1 - 2 lambda) phi' + lambda (1 - lambda) phi''.
  // Simultaneously diagonalized, F'' = -2 sum_k z_k^2 mu_k / (1 + (mu_k - 1) lambda)^3 < 0: F is
  // strictly concave on (0, 1) with F'(0) = |L^-1 d|^2 > 0 > F'(1) = -d^T Sa^-1 d, so the
  // maximizer is the root of F'. Newton's method on F', kept inside the bracket [lo, hi] that
  // F'(lo) > 0 > F'(hi) maintains (a bisection step whenever Newton leaves it), converges
  // quadratically in a few 3 x 3 solves (tested against a 60-step bisection).
  if (d.squaredNorm() == 0.0) return 0.5;  // concentric: F = 0 everywhere
  const Eigen::Matrix3d D = Sa - Sb;
  double lo = 0.0, hi = 1.0, lam = 0.5;
  for (int it = 0; it < 100; ++it) {
    const Eigen::Matrix3d S = lam * Sa + (1.0 - lam) * Sb;
    const Eigen::LLT<Eigen::Matrix3d> llt(S);
    const Eigen::Vector3d y = llt.solve(d);
    const Eigen::Vector3d Dy = D * y;
    const Eigen::Vector3d w = llt.solve(Dy);
    const double phi = d.dot(y), dphi = -y.dot(Dy), ddphi = 2.0 * Dy.dot(w);
    const double l1 = lam * (1.0 - lam);
    const double dF = (1.0 - 2.0 * lam) * phi + l1 * dphi;
    const double ddF = -2.0 * phi + 2.0 * (1.0 - 2.0 * lam) * dphi + l1 * ddphi;
    (dF > 0.0 ? lo : hi) = lam;
    if (dF == 0.0) return lam;
    double next = ddF < 0.0 ? lam - dF / ddF : 0.5 * (lo + hi);
    if (!(next > lo && next < hi)) next = 0.5 * (lo + hi);
    const double step = std::abs(next - lam);
    lam = next;
    if (step <= 1e-15 || hi - lo <= 1e-15) break;
  }
  return lam;
}

ValueGradient agentObstacleSeparation(const RobotModel& robot, RobotDataTpl<AD>& ad,
                                      const VecJ<double>& q, int k, const Ellipsoid& obstacle) {
  const int n = robot.nq();
  VecJ<AD> qa(n);
  seedAD(qa, q, 0, n);
  forwardKinematics(robot, ad, qa);
  std::array<WorldEllipsoid<AD>, kMaxVolumes> vols;
  agentVolumes(robot, ad, vols);
  return fromAD(ellipsoidSeparation<AD>(vols[static_cast<std::size_t>(k)], toWorld<AD>(obstacle)),
                n);
}

ValueGradient objectObstacleSeparation(const CoupledAgentModel& model, RobotDataTpl<AD>& ad,
                                       const VecJ<double>& q, const Ellipsoid& obstacle) {
  const int n = model.nq();
  VecJ<AD> qa(n);
  seedAD(qa, q, 0, n);
  forwardKinematics(model.robot, ad, qa);
  const Vec3<AD> p_O = ad.p_E + ad.R_E * model.grasp.p_EO.cast<AD>();
  const Mat3<AD> R_O = ad.R_E * model.grasp.R_EO.cast<AD>();
  const WorldEllipsoid<AD> vol = objectVolume<AD>(model.object, p_O, R_O);
  return fromAD(ellipsoidSeparation<AD>(vol, toWorld<AD>(obstacle)), n);
}

ValueGradient agentAgentSeparation(const RobotModel& robot, RobotDataTpl<AD>& ad,
                                   const VecJ<double>& q, int k,
                                   const WorldEllipsoid<double>& other) {
  const int n = robot.nq();
  VecJ<AD> qa(n);
  seedAD(qa, q, 0, n);
  forwardKinematics(robot, ad, qa);
  std::array<WorldEllipsoid<AD>, kMaxVolumes> vols;
  agentVolumes(robot, ad, vols);
  WorldEllipsoid<AD> o;
  o.c = other.c.cast<AD>();
  o.Sigma = other.Sigma.cast<AD>();
  return fromAD(ellipsoidSeparation<AD>(vols[static_cast<std::size_t>(k)], o), n);
}

ValueGradient manipulabilityDeterminantGradient(const RobotModel& robot, RobotDataTpl<AD>& ad,
                                                const VecJ<double>& q) {
  const int n = robot.nq();
  VecJ<AD> qa(n);
  seedAD(qa, q, 0, n);
  forwardKinematics(robot, ad, qa);
  computeJacobian(robot, ad);
  return fromAD(manipulabilityDeterminant(ad), n);
}

ValueGradient objectPitch(const CoupledAgentModel& model, RobotDataTpl<AD>& ad,
                          const VecJ<double>& q) {
  const int n = model.nq();
  VecJ<AD> qa(n);
  seedAD(qa, q, 0, n);
  forwardKinematics(model.robot, ad, qa);
  const Mat3<AD> R_O = ad.R_E * model.grasp.R_EO.cast<AD>();
  return fromAD(eulerXYZFromRotation<AD>(R_O)(1), n);
}

}  // namespace cotrans
