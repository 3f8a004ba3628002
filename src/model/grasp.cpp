#include "cotrans/model/grasp.hpp"

#include <cmath>

#include <Eigen/Geometry>

namespace cotrans {

Eigen::MatrixXd graspMatrix(const std::vector<MatTT<double>>& J_Oi) {
  if (J_Oi.empty()) return {};
  const Eigen::Index m = J_Oi.front().rows();
  Eigen::MatrixXd G(m * static_cast<Eigen::Index>(J_Oi.size()), m);
  for (std::size_t i = 0; i < J_Oi.size(); ++i)
    G.middleRows(static_cast<Eigen::Index>(i) * m, m) = J_Oi[i];
  return G;
}

VecT<double> poseError(const std::vector<TaskComponent>& task, const Eigen::Vector3d& p_a,
                       const Eigen::Matrix3d& R_a, const Eigen::Vector3d& p_b,
                       const Eigen::Matrix3d& R_b) {
  Vec6<double> e;
  e.head<3>() = p_b - p_a;
  const Eigen::AngleAxisd aa(R_b * R_a.transpose());
  e.tail<3>() = aa.angle() * aa.axis();
  return selectRows<double>(task, e);
}

VecJ<double> jointRangeMidpoint(const RobotModel& robot) {
  VecJ<double> q(robot.nq());
  for (int k = 0; k < robot.nq(); ++k) {
    const Joint& j = robot.joints[static_cast<std::size_t>(k)];
    q(k) = (std::isfinite(j.lower) && std::isfinite(j.upper)) ? 0.5 * (j.lower + j.upper) : 0.0;
  }
  return q;
}

IkResult inverseKinematics(const RobotModel& robot, const ObjectModel& obj, const Grasp& grasp,
                           const Eigen::Vector3d& p_O, const Eigen::Matrix3d& R_O,
                           const VecJ<double>& seed, RobotData& d, const IkSettings& settings) {
  IkResult res;
  res.q = seed;
  const int n = robot.nq();
  const VecJ<double> zero = VecJ<double>::Zero(n);
  GraspKinematicsTpl<double> k;
  auto error_at = [&](const VecJ<double>& q) {
    forwardKinematics(robot, d, q);
    const Eigen::Vector3d p = d.p_E + d.R_E * grasp.p_EO;
    const Eigen::Matrix3d R = d.R_E * grasp.R_EO;
    return poseError(robot.task, p, R, p_O, R_O);
  };
  VecT<double> e = error_at(res.q);
  double err = e.norm();
  for (res.iterations = 0; res.iterations < settings.max_iterations && err > settings.tolerance;
       ++res.iterations) {
    computeJacobian(robot, d);
    computeGraspKinematics(robot, obj, grasp, d, zero, k);
    const MatTJ<double> Jt = k.J_iO * d.J;  // twist of O per joint rate
    const MatTT<double> JJt = Jt * Jt.transpose();
    const VecJ<double> step = Jt.transpose() * JJt.ldlt().solve(e);
    double alpha = 1.0;
    VecJ<double> q_try = res.q + step;
    VecT<double> e_try = error_at(q_try);
    while (e_try.norm() >= err && alpha > 1e-6) {
      alpha *= 0.5;
      q_try = res.q + alpha * step;
      e_try = error_at(q_try);
    }
    if (e_try.norm() >= err) break;  // no progress: a local minimum of the error
    res.q = q_try;
    e = e_try;
    err = e.norm();
  }
  res.residual = err;
  res.converged = err <= settings.tolerance * 10.0 || err <= 1e-10;
  res.within_limits = true;
  for (int j = 0; j < n; ++j) {
    const Joint& jt = robot.joints[static_cast<std::size_t>(j)];
    if (res.q(j) < jt.lower || res.q(j) > jt.upper) res.within_limits = false;
  }
  return res;
}

void poseFromObjectCoordinates(const ObjectModel& obj, const VecT<double>& x_O,
                               const Eigen::Vector3d& p_ref, const Eigen::Matrix3d& R_ref,
                               Eigen::Vector3d& p_O, Eigen::Matrix3d& R_O) {
  Vec6<double> full;
  full.head<3>() = p_ref;
  full.tail<3>() = eulerXYZFromRotation<double>(R_ref);
  for (int r = 0; r < obj.m(); ++r) full(obj.taskRow(r)) = x_O(r);
  p_O = full.head<3>();
  R_O = rotationFromEulerXYZ<double>(Vec3<double>(full.tail<3>()));
}

}  // namespace cotrans
