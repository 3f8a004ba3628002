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
  // Simultaneous diagonalization: with Sb = L L^T and L^-1 Sa L^-T = Q diag(mu) Q^T,
  // S = L Q diag(1 + a_k lambda) Q^T L^T (a_k = mu_k - 1), so with z = Q^T L^-1 d
  //   phi = sum z_k^2 / den_k,  phi' = -sum z_k^2 a_k / den_k^2,  phi'' = 2 sum z_k^2 a_k^2 /
  //   den_k^3  (den_k = 1 + a_k lambda > 0 on [0, 1]),
  //   F' = (1 - 2 lambda) phi + lambda (1 - lambda) phi',
  //   F'' = -2 phi + 2 (1 - 2 lambda) phi' + lambda (1 - lambda) phi''
  //       = -2 sum_k z_k^2 mu_k / den_k^3 < 0:
  // F is strictly concave on (0, 1) with F'(0) = |L^-1 d|^2 > 0 > F'(1) = -d^T Sa^-1 d, so the
  // maximizer is the root of F'. Newton's method on F', kept inside the bracket [lo, hi] that
  // F'(lo) > 0 > F'(hi) maintains (a bisection step whenever Newton leaves it), converges
  // quadratically; after the one 3 x 3 factorization and eigendecomposition each iteration is
  // a few scalar operations (tested against a golden-section search on F's values).
  if (d.squaredNorm() == 0.0) return 0.5;  // concentric: F = 0 everywhere
  const Eigen::LLT<Eigen::Matrix3d> llt(Sb);
  const auto L = llt.matrixL();
  const Eigen::Matrix3d LiSa = L.solve(Sa);       // L^-1 Sa
  Eigen::Matrix3d M = L.solve(LiSa.transpose());  // L^-1 Sa L^-T
  M = (0.5 * (M + M.transpose())).eval();
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(M);
  const Eigen::Vector3d z = eig.eigenvectors().transpose() * L.solve(d);
  const Eigen::Vector3d z2 = z.cwiseAbs2();
  const Eigen::Vector3d a = eig.eigenvalues().array() - 1.0;
  double lo = 0.0, hi = 1.0, lam = 0.5;
  for (int it = 0; it < 100; ++it) {
    double phi = 0.0, dphi = 0.0, ddphi = 0.0;
    for (int k = 0; k < 3; ++k) {
      const double inv = 1.0 / (1.0 + a(k) * lam);
      const double t = z2(k) * inv;
      phi += t;
      dphi -= t * a(k) * inv;
      ddphi += 2.0 * t * a(k) * a(k) * inv * inv;
    }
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
