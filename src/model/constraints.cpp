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

namespace {

// One step of the safeguarded Newton method on F'(lambda), F = lambda (1 - lambda) phi, from
// phi and its first two derivatives at lam: the bracket [lo, hi] with F'(lo) > 0 > F'(hi) is
// updated, and a Newton step that leaves it is replaced by bisection. True when converged.
bool newtonStepOnFprime(double phi, double dphi, double ddphi, double& lam, double& lo,
                        double& hi) {
  const double l1 = lam * (1.0 - lam);
  const double dF = (1.0 - 2.0 * lam) * phi + l1 * dphi;
  const double ddF = -2.0 * phi + 2.0 * (1.0 - 2.0 * lam) * dphi + l1 * ddphi;
  if (dF == 0.0) return true;
  (dF > 0.0 ? lo : hi) = lam;
  double next = ddF < 0.0 ? lam - dF / ddF : 0.5 * (lo + hi);
  // A Newton step below the tolerance: lam is the root to rounding. (Without this test a step
  // that rounds onto the end of the bracket that lam just became was replaced by bisection,
  // which threw the converged iterate back to the middle of a bracket whose far end had not
  // moved since the first iterations: about 30 more iterations to converge to it again, on
  // about a third of the pairs of a closed loop.)
  if (ddF < 0.0 && std::abs(next - lam) <= 1e-15) {
    if (next > lo && next < hi) lam = next;
    return true;
  }
  if (!(next > lo && next < hi)) next = 0.5 * (lo + hi);
  const double step = std::abs(next - lam);
  lam = next;
  return step <= 1e-15 || hi - lo <= 1e-15;
}

double lambdaByDiagonalization(const Eigen::Vector3d& d, const Eigen::Matrix3d& Sa,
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
    if (newtonStepOnFprime(phi, dphi, ddphi, lam, lo, hi)) break;
  }
  return lam;
}

// The adjugate (transposed cofactor matrix) of a 3 x 3 matrix: X adj(X) = det(X) I.
Eigen::Matrix3d adjugate(const Eigen::Matrix3d& X) {
  Eigen::Matrix3d A;
  A(0, 0) = X(1, 1) * X(2, 2) - X(1, 2) * X(2, 1);
  A(0, 1) = X(0, 2) * X(2, 1) - X(0, 1) * X(2, 2);
  A(0, 2) = X(0, 1) * X(1, 2) - X(0, 2) * X(1, 1);
  A(1, 0) = X(1, 2) * X(2, 0) - X(1, 0) * X(2, 2);
  A(1, 1) = X(0, 0) * X(2, 2) - X(0, 2) * X(2, 0);
  A(1, 2) = X(0, 2) * X(1, 0) - X(0, 0) * X(1, 2);
  A(2, 0) = X(1, 0) * X(2, 1) - X(1, 1) * X(2, 0);
  A(2, 1) = X(0, 1) * X(2, 0) - X(0, 0) * X(2, 1);
  A(2, 2) = X(0, 0) * X(1, 1) - X(0, 1) * X(1, 0);
  return A;
}

// Forward kinematics at q with every joint direction seeded: ad's poses then carry d/dq.
void seededForwardKinematics(const RobotModel& robot, RobotDataTpl<AD>& ad, const VecJ<double>& q) {
  const int n = robot.nq();
  VecJ<AD> qa(n);
  seedAD(qa, q, 0, n);
  forwardKinematics(robot, ad, qa);
}

// The robot's bounding volumes in world axes at q, with their derivatives in q.
std::array<WorldEllipsoid<AD>, kMaxVolumes> seededAgentVolumes(const RobotModel& robot,
                                                               RobotDataTpl<AD>& ad,
                                                               const VecJ<double>& q) {
  seededForwardKinematics(robot, ad, q);
  std::array<WorldEllipsoid<AD>, kMaxVolumes> vols;
  agentVolumes(robot, ad, vols);
  return vols;
}

}  // namespace

double ellipsoidSeparationLambda(const Eigen::Vector3d& d, const Eigen::Matrix3d& Sa,
                                 const Eigen::Matrix3d& Sb) {
  // phi(lambda) = d^T S(lambda)^-1 d = n(lambda) / p(lambda) with S = Sb + lambda D, D = Sa - Sb:
  //   p = det S = p0 + p1 l + p2 l^2 + p3 l^3,  p0 = det Sb, p1 = tr(adj(Sb) D),
  //       p2 = tr(Sb adj(D)), p3 = det D;
  //   n = d^T adj(S) d = n0 + n1 l + n2 l^2,  n0 = d^T adj(Sb) d, n2 = d^T adj(D) d,
  //       n1 = d^T adj(Sa) d - n0 - n2 (n(1) = d^T adj(Sa) d).
  // The same safeguarded Newton on F' as lambdaByDiagonalization, on these polynomials: a few
  // scalar operations per iteration after about 100 for the coefficients. When a value of p or
  // n at an iterate cancels more than 6 of its digits (nearly degenerate, aligned ellipsoids),
  // the diagonalization, which does not cancel, takes over.
  if (d.squaredNorm() == 0.0) return 0.5;  // concentric: F = 0 everywhere
  const Eigen::Matrix3d D = Sa - Sb;
  const Eigen::Matrix3d adjB = adjugate(Sb), adjD = adjugate(D);
  const double p0 = Sb.determinant(), p1 = (adjB * D).trace(), p2 = (Sb * adjD).trace(),
               p3 = D.determinant();
  const double n0 = d.dot(adjB * d), n2 = d.dot(adjD * d);
  const double n1 = d.dot(adjugate(Sa) * d) - n0 - n2;
  constexpr double kCancel = 1e-6;
  double lo = 0.0, hi = 1.0, lam = 0.5;
  for (int it = 0; it < 100; ++it) {
    const double l = lam;
    const double p = p0 + l * (p1 + l * (p2 + l * p3));
    const double n = n0 + l * (n1 + l * n2);
    const double p_abs = std::abs(p0) + l * (std::abs(p1) + l * (std::abs(p2) + l * std::abs(p3)));
    const double n_abs = std::abs(n0) + l * (std::abs(n1) + l * std::abs(n2));
    if (!(p > kCancel * p_abs && n > kCancel * n_abs)) return lambdaByDiagonalization(d, Sa, Sb);
    const double dp = p1 + l * (2.0 * p2 + 3.0 * l * p3), ddp = 2.0 * p2 + 6.0 * l * p3;
    const double dn = n1 + 2.0 * l * n2, ddn = 2.0 * n2;
    const double phi = n / p;
    const double dphi = (dn - phi * dp) / p;
    const double ddphi = (ddn - 2.0 * dphi * dp - phi * ddp) / p;
    if (newtonStepOnFprime(phi, dphi, ddphi, lam, lo, hi)) break;
  }
  return lam;
}

ValueGradient agentObstacleSeparation(const RobotModel& robot, RobotDataTpl<AD>& ad,
                                      const VecJ<double>& q, int k, const Ellipsoid& obstacle) {
  const int n = robot.nq();
  const std::array<WorldEllipsoid<AD>, kMaxVolumes> vols = seededAgentVolumes(robot, ad, q);
  return fromAD(ellipsoidSeparation<AD>(vols[static_cast<std::size_t>(k)], toWorld<AD>(obstacle)),
                n);
}

ValueGradient objectObstacleSeparation(const CoupledAgentModel& model, RobotDataTpl<AD>& ad,
                                       const VecJ<double>& q, const Ellipsoid& obstacle) {
  const int n = model.nq();
  seededForwardKinematics(model.robot, ad, q);
  const Vec3<AD> p_O = ad.p_E + ad.R_E * model.grasp.p_EO.cast<AD>();
  const Mat3<AD> R_O = ad.R_E * model.grasp.R_EO.cast<AD>();
  const WorldEllipsoid<AD> vol = objectVolume<AD>(model.object, p_O, R_O);
  return fromAD(ellipsoidSeparation<AD>(vol, toWorld<AD>(obstacle)), n);
}

ValueGradient agentAgentSeparation(const RobotModel& robot, RobotDataTpl<AD>& ad,
                                   const VecJ<double>& q, int k,
                                   const WorldEllipsoid<double>& other) {
  const int n = robot.nq();
  const std::array<WorldEllipsoid<AD>, kMaxVolumes> vols = seededAgentVolumes(robot, ad, q);
  WorldEllipsoid<AD> o;
  o.c = other.c.cast<AD>();
  o.Sigma = other.Sigma.cast<AD>();
  return fromAD(ellipsoidSeparation<AD>(vols[static_cast<std::size_t>(k)], o), n);
}

ValueGradient manipulabilityDeterminantGradient(const RobotModel& robot, RobotDataTpl<AD>& ad,
                                                const VecJ<double>& q) {
  const int n = robot.nq();
  seededForwardKinematics(robot, ad, q);
  computeJacobian(robot, ad);
  return fromAD(manipulabilityDeterminant(ad), n);
}

ValueGradient objectPitch(const CoupledAgentModel& model, RobotDataTpl<AD>& ad,
                          const VecJ<double>& q) {
  const int n = model.nq();
  seededForwardKinematics(model.robot, ad, q);
  const Mat3<AD> R_O = ad.R_E * model.grasp.R_EO.cast<AD>();
  return fromAD(eulerXYZFromRotation<AD>(R_O)(1), n);
}

}  // namespace cotrans
