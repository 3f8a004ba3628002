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
  // Simultaneous diagonalization: Sb = L L^T, L^-1 Sa L^-T = U diag(mu) U^T, z = U^T L^-1 d.
  // Then lambda Sa + (1 - lambda) Sb = L U diag(1 + lambda (mu_k - 1)) U^T L^T and
  //   F(lambda) = lambda (1 - lambda) sum_k z_k^2 / (1 + a_k lambda),  a_k = mu_k - 1,
  //   F'(lambda) = sum_k z_k^2 (1 - 2 lambda - a_k lambda^2) / (1 + a_k lambda)^2,
  // F is concave on (0, 1) with F'(0) = |z|^2 > 0 > F'(1) = -sum z_k^2 / mu_k: bisection on F'
  // finds the maximizer (three terms per step instead of a 3 x 3 solve).
  const Eigen::LLT<Eigen::Matrix3d> llt(Sb);
  const Eigen::Matrix3d L = llt.matrixL();
  const Eigen::Matrix3d Li = L.inverse();
  const Eigen::Matrix3d C = Li * Sa * Li.transpose();
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(0.5 * (C + C.transpose()));
  const Eigen::Vector3d z = es.eigenvectors().transpose() * (Li * d);
  const Eigen::Vector3d z2 = z.cwiseProduct(z);
  const Eigen::Vector3d a = es.eigenvalues().array() - 1.0;
  if (z2.sum() == 0.0) return 0.5;  // concentric: F = 0 everywhere
  double lo = 0.0, hi = 1.0;
  for (int it = 0; it < 60 && hi - lo > 1e-15; ++it) {
    const double lam = 0.5 * (lo + hi);
    double dF = 0.0;
    for (int k = 0; k < 3; ++k) {
      const double den = 1.0 + a(k) * lam;
      dF += z2(k) * (1.0 - 2.0 * lam - a(k) * lam * lam) / (den * den);
    }
    (dF > 0.0 ? lo : hi) = lam;
  }
  return 0.5 * (lo + hi);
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
