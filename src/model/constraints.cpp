#include "cotrans/model/constraints.hpp"

#include <cmath>

namespace cotrans {

namespace {

double separationObjective(const Eigen::Vector3d& d, const Eigen::Matrix3d& Sa,
                           const Eigen::Matrix3d& Sb, double lam) {
  const Eigen::Matrix3d Sl = lam * Sa + (1.0 - lam) * Sb;
  return lam * (1.0 - lam) * d.dot(Sl.llt().solve(d));
}

ValueGradient fromAD(const AD& s, int n) {
  ValueGradient vg;
  vg.value = s.value();
  vg.gradient = s.derivatives().size() == n ? VecJ<double>(s.derivatives()) : VecJ<double>::Zero(n);
  return vg;
}

}  // namespace

double ellipsoidSeparationLambda(const Eigen::Vector3d& d, const Eigen::Matrix3d& Sa,
                                 const Eigen::Matrix3d& Sb) {
  // golden-section search: F is concave on (0, 1)
  constexpr double kInvPhi = 0.6180339887498949;
  double lo = 0.0, hi = 1.0;
  double x1 = hi - kInvPhi * (hi - lo), x2 = lo + kInvPhi * (hi - lo);
  double f1 = separationObjective(d, Sa, Sb, x1), f2 = separationObjective(d, Sa, Sb, x2);
  for (int it = 0; it < 64 && hi - lo > 1e-14; ++it) {
    if (f1 < f2) {
      lo = x1;
      x1 = x2;
      f1 = f2;
      x2 = lo + kInvPhi * (hi - lo);
      f2 = separationObjective(d, Sa, Sb, x2);
    } else {
      hi = x2;
      x2 = x1;
      f2 = f1;
      x1 = hi - kInvPhi * (hi - lo);
      f1 = separationObjective(d, Sa, Sb, x1);
    }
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
