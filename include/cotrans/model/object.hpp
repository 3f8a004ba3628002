// The transported object: Newton-Euler dynamics in the task space, paper Section 3.1.2,
// eq. (object dynamics):
//   xdot_O = J_Or(eta_O)^-1 v_O,                         (object dynamics_1)
//   lambda_O = M_O(x_O) vdot_O + C_O(x_O, v_O) v_O + g_O, (object dynamics_2)
// with v_O = [v_L; omega] in world coordinates, so M_O = diag(m I, R I_b R^T),
// C_O v_O = [0; omega x (R I_b R^T omega)], g_O = [-m gravity; 0]. When the task space is a subset
// of [v; omega] (the planar example: x, y, z, omega_x) every term is the selected block.
#pragma once

#include <string>
#include <vector>

#include "cotrans/common/math.hpp"
#include "cotrans/model/robot.hpp"

namespace cotrans {

struct ObjectModel {
  std::string name = "object";
  double mass = 0.5;
  Eigen::Matrix3d inertia = Eigen::Matrix3d::Identity() * 0.05;  ///< about the COM, body axes
  Ellipsoid volume;                 ///< bounding ellipsoid C_O in the object frame
  std::vector<TaskComponent> task;  ///< same components as every agent's task space
  Eigen::Vector3d gravity = Eigen::Vector3d(0, 0, -9.81);
  int m() const { return static_cast<int>(task.size()); }
  int taskRow(int r) const { return static_cast<int>(task[static_cast<std::size_t>(r)]); }
  /// Throws std::invalid_argument naming the field when the parameters are not physical.
  void validate() const;
};

/// Task-space coordinates x_O of a pose: the selected entries of [p_O; eta_O], eta_O the x-y-z
/// Euler angles of R_O (a linear row selects its position coordinate, omega_x phi, ...).
template <class S>
VecT<S> objectCoordinates(const ObjectModel& obj, const Vec3<S>& p_O, const Mat3<S>& R_O) {
  Vec6<S> full;
  full.template head<3>() = p_O;
  full.template tail<3>() = eulerXYZFromRotation<S>(R_O);
  VecT<S> x(obj.m());
  for (int r = 0; r < obj.m(); ++r) x(r) = full(obj.taskRow(r));
  return x;
}

/// Whether task row r is an angle (omega_x, omega_y or omega_z: its coordinate an Euler angle).
inline bool isAngleRow(const std::vector<TaskComponent>& task, int r) {
  return static_cast<int>(task[static_cast<std::size_t>(r)]) >= 3;
}

/// The object's task error x_O - x_ref with each angle row wrapped into [-pi, pi) (wrapAngle):
/// the error of the paper's cost (eq. cost_function) and of the goal test, the same whatever
/// whole turns the angles differ by.
inline VecT<double> objectTaskError(const std::vector<TaskComponent>& task, const VecT<double>& x_O,
                                    const VecT<double>& x_ref) {
  VecT<double> e = x_O - x_ref;
  for (int r = 0; r < e.size(); ++r)
    if (isAngleRow(task, r)) e(r) = wrapAngle(e(r));
  return e;
}

/// Selected block S A S^T of a 6x6 matrix and selected entries of a 6-vector.
template <class S>
MatTT<S> selectBlock(const std::vector<TaskComponent>& task, const Mat6<S>& A) {
  const int m = static_cast<int>(task.size());
  MatTT<S> out(m, m);
  for (int r = 0; r < m; ++r)
    for (int c = 0; c < m; ++c)
      out(r, c) = A(static_cast<int>(task[static_cast<std::size_t>(r)]),
                    static_cast<int>(task[static_cast<std::size_t>(c)]));
  return out;
}
template <class S>
VecT<S> selectRows(const std::vector<TaskComponent>& task, const Vec6<S>& v) {
  const int m = static_cast<int>(task.size());
  VecT<S> out(m);
  for (int r = 0; r < m; ++r) out(r) = v(static_cast<int>(task[static_cast<std::size_t>(r)]));
  return out;
}
/// The 6-vector whose selected entries are v and whose other entries are zero.
template <class S>
Vec6<S> expandRows(const std::vector<TaskComponent>& task, const VecT<S>& v) {
  Vec6<S> out = Vec6<S>::Zero();
  for (std::size_t r = 0; r < task.size(); ++r)
    out(static_cast<int>(task[r])) = v(static_cast<int>(r));
  return out;
}

/// M_O(x_O): task-space inertia of the object at orientation R_O.
template <class S>
MatTT<S> objectInertia(const ObjectModel& obj, const Mat3<S>& R_O) {
  Mat6<S> M = Mat6<S>::Zero();
  M.template topLeftCorner<3, 3>() = S(obj.mass) * Mat3<S>::Identity();
  M.template bottomRightCorner<3, 3>() = R_O * obj.inertia.template cast<S>() * R_O.transpose();
  return selectBlock<S>(obj.task, M);
}

/// C_O(x_O, v_O) v_O: gyroscopic term of the object.
template <class S>
VecT<S> objectBias(const ObjectModel& obj, const Mat3<S>& R_O, const VecT<S>& v_O) {
  const Vec6<S> v = expandRows<S>(obj.task, v_O);
  const Vec3<S> w = v.template tail<3>();
  const Mat3<S> I_W = R_O * obj.inertia.template cast<S>() * R_O.transpose();
  Vec6<S> b = Vec6<S>::Zero();
  b.template tail<3>() = w.cross(I_W * w);
  return selectRows<S>(obj.task, b);
}

/// g_O: gravity wrench that the grasps must supply to hold the object still.
template <class S>
VecT<S> objectGravity(const ObjectModel& obj) {
  Vec6<S> g = Vec6<S>::Zero();
  g.template head<3>() = (-obj.mass * obj.gravity).template cast<S>();
  return selectRows<S>(obj.task, g);
}

/// J_Or(eta_O) = diag(I_3, J_{O_r,theta}(eta_O)), selected block: v_O = J_Or xdot_O.
template <class S>
MatTT<S> objectRepresentationJacobian(const ObjectModel& obj, const Vec3<S>& eta_O) {
  Mat6<S> J = Mat6<S>::Identity();
  J.template bottomRightCorner<3, 3>() = eulerRateJacobian<S>(eta_O);
  return selectBlock<S>(obj.task, J);
}

}  // namespace cotrans
