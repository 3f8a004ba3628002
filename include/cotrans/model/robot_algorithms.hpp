// Kinematics and rigid-body dynamics of one agent's chain, templated on the scalar type so the
// same code gives values (double) and exact derivatives (AD). Functions take
// (const RobotModel&, RobotDataTpl<S>&) and write only into the data; nothing allocates.
//
// Paper, Section 3.1.1: forward kinematics p_E, eta_E; J_i of eq. (diff_kinematics_2); the
// joint-space dynamics B_i, N_i, g_i of eq. (manipulator joint space dynamics); the task-space
// terms M_i, C_i, g_i of eq. (manipulator task space dynamics); tau_i = J_i^T u_i, eq. (tau and u).
#pragma once

#include <array>
#include <cmath>
#include <limits>

#include <Eigen/Cholesky>

#include "cotrans/common/math.hpp"
#include "cotrans/model/robot.hpp"

namespace cotrans {

/// Every buffer an evaluation of one RobotModel writes. World-frame quantities.
template <class S>
struct RobotDataTpl {
  explicit RobotDataTpl(const RobotModel& model) { resize(model.nq(), model.m()); }
  void resize(int nj, int nt) {
    J6.setZero(6, nj);
    J.setZero(nt, nj);
    B.setZero(nj, nj);
    h.setZero(nj);
    g_q.setZero(nj);
    tau.setZero(nj);
    M.setZero(nt, nt);
    Cv.setZero(nt);
    g.setZero(nt);
    Jdot_qdot.setZero(nt);
    Binv_JT.setZero(nj, nt);
  }
  // forward kinematics: link frames, joint axes, centres of mass
  std::array<Mat3<S>, kMaxJoints> R_link;  ///< R_WLk
  std::array<Vec3<S>, kMaxJoints> p_link;  ///< p_WLk (link frame origin, on the joint axis)
  std::array<Vec3<S>, kMaxJoints> axis;    ///< joint axis in world
  std::array<Vec3<S>, kMaxJoints> p_com;   ///< p_WCk
  Mat3<S> R_E;                             ///< end-effector orientation R_WE
  Vec3<S> p_E;                             ///< end-effector position p_WE
  // recursive Newton-Euler temporaries
  std::array<Vec3<S>, kMaxJoints> w, wd, a, f, n;
  // outputs
  Mat6J<S> J6;         ///< spatial Jacobian [v_E; omega] = J6 qdot (world frame, at p_E)
  MatTJ<S> J;          ///< task-space Jacobian J_i (selected rows of J6)
  Vec6<S> Jdot_qdot6;  ///< d/dt(J6) qdot (classical acceleration of E at qddot = 0)
  VecT<S> Jdot_qdot;
  MatJJ<S> B;        ///< joint-space inertia B_i
  VecJ<S> h;         ///< N_i qdot + g_q (bias forces)
  VecJ<S> g_q;       ///< joint-space gravity g_{q_i}
  VecJ<S> tau;       ///< inverse dynamics output
  MatTT<S> M;        ///< task-space inertia M_i
  VecT<S> Cv;        ///< C_i v_i
  VecT<S> g;         ///< task-space gravity g_i
  MatJT<S> Binv_JT;  ///< B^-1 J^T
};
using RobotData = RobotDataTpl<double>;

/// Link frames, joint axes, centres of mass and the end-effector pose at q.
template <class S, class VecQ>
void forwardKinematics(const RobotModel& model, RobotDataTpl<S>& d, const VecQ& q) {
  Mat3<S> R_parent = Mat3<S>::Identity();
  Vec3<S> p_parent = Vec3<S>::Zero();
  for (int k = 0; k < model.nq(); ++k) {
    const Joint& jt = model.joints[static_cast<std::size_t>(k)];
    const Link& ln = model.links[static_cast<std::size_t>(k)];
    const Mat3<S> R_joint = R_parent * jt.origin.R.template cast<S>();
    const Vec3<S> p_joint = p_parent + R_parent * jt.origin.p.template cast<S>();
    d.axis[k] = R_joint * jt.axis.template cast<S>();
    if (jt.type == JointType::kRevolute) {
      d.R_link[k] = R_joint * axisAngle<S>(jt.axis, S(q(k)));
      d.p_link[k] = p_joint;
    } else {
      d.R_link[k] = R_joint;
      d.p_link[k] = p_joint + d.axis[k] * S(q(k));
    }
    d.p_com[k] = d.p_link[k] + d.R_link[k] * ln.com.template cast<S>();
    R_parent = d.R_link[k];
    p_parent = d.p_link[k];
  }
  d.R_E = R_parent * model.ee.R.template cast<S>();
  d.p_E = p_parent + R_parent * model.ee.p.template cast<S>();
}

/// Spatial Jacobian J6 at the end-effector and its task rows J (after forwardKinematics).
template <class S>
void computeJacobian(const RobotModel& model, RobotDataTpl<S>& d) {
  const int n = model.nq();
  d.J6.setZero(6, n);
  for (int k = 0; k < n; ++k) {
    if (model.joints[static_cast<std::size_t>(k)].type == JointType::kRevolute) {
      d.J6.template block<3, 1>(0, k) = d.axis[k].cross(d.p_E - d.p_link[k]);
      d.J6.template block<3, 1>(3, k) = d.axis[k];
    } else {
      d.J6.template block<3, 1>(0, k) = d.axis[k];
    }
  }
  d.J.resize(model.m(), n);
  for (int r = 0; r < model.m(); ++r) d.J.row(r) = d.J6.row(model.taskRow(r));
}

/// The time derivative of the spatial Jacobian, d/dt J6 (after forwardKinematics and
/// computeJacobian at q), at joint rates qd, so that Jdot6 qd = Jdot_qdot6. Joint k's axis a_k is
/// fixed in its parent link, which turns at omega_{k-1} = sum_{j<k, revolute} a_j qd_j, so
/// a_k' = omega_{k-1} x a_k; a revolute column [a_k x (p_E - p_k); a_k] has the derivative
/// [a_k' x (p_E - p_k) + a_k x (v_E - v_k); a_k'] with v_E - v_k = omega_{k-1} x (p_E - p_k) +
/// sum_{j>=k} J6v_j qd_j (the part of the motion between the joint and E); a prismatic column
/// [a_k; 0] has [a_k'; 0]. O(n^2); checked against finite differences of J6 along qd.
template <class S, class VecQd>
void computeJacobianDot(const RobotModel& model, const RobotDataTpl<S>& d, const VecQd& qd,
                        Mat6J<S>& Jdot6) {
  const int n = model.nq();
  Jdot6.setZero(6, n);
  Vec3<S> omega = Vec3<S>::Zero();  // omega_{k-1}, the parent link's angular velocity
  for (int k = 0; k < n; ++k) {
    const Vec3<S> a = d.axis[k];
    const Vec3<S> a_dot = omega.cross(a);
    if (model.joints[static_cast<std::size_t>(k)].type == JointType::kRevolute) {
      const Vec3<S> r = d.p_E - d.p_link[k];
      Vec3<S> v_rel = omega.cross(r);
      for (int j = k; j < n; ++j) v_rel += d.J6.template block<3, 1>(0, j) * S(qd(j));
      Jdot6.template block<3, 1>(0, k) = a_dot.cross(r) + a.cross(v_rel);
      Jdot6.template block<3, 1>(3, k) = a_dot;
      omega += a * S(qd(k));
    } else {
      Jdot6.template block<3, 1>(0, k) = a_dot;
    }
  }
}

/// Joint-space inertia from the links' centre-of-mass Jacobians,
/// B(q) = sum_l m_l Jv_l^T Jv_l + Jw_l^T I_l Jw_l (after forwardKinematics). An independent second
/// algorithm for B, used to cross-check computeMassMatrix.
template <class S>
void computeMassMatrixFromJacobians(const RobotModel& model, RobotDataTpl<S>& d) {
  const int n = model.nq();
  d.B.setZero(n, n);
  Eigen::Matrix<S, 3, Eigen::Dynamic, 0, 3, kMaxJoints> Jv(3, n), Jw(3, n);
  for (int l = 0; l < n; ++l) {
    const Link& ln = model.links[static_cast<std::size_t>(l)];
    if (ln.mass == 0.0 && ln.inertia.isZero(0.0)) continue;
    Jv.setZero(3, n);
    Jw.setZero(3, n);
    for (int k = 0; k <= l; ++k) {
      if (model.joints[static_cast<std::size_t>(k)].type == JointType::kRevolute) {
        Jv.col(k) = d.axis[k].cross(d.p_com[l] - d.p_link[k]);
        Jw.col(k) = d.axis[k];
      } else {
        Jv.col(k) = d.axis[k];
      }
    }
    const Mat3<S> I_W = d.R_link[l] * ln.inertia.template cast<S>() * d.R_link[l].transpose();
    d.B.noalias() += S(ln.mass) * (Jv.transpose() * Jv);
    d.B.noalias() += Jw.transpose() * (I_W * Jw);
  }
}

/// Forward velocity/acceleration pass of the recursive Newton-Euler algorithm: link angular
/// velocity w, angular acceleration wd and acceleration a of each link origin, with base
/// acceleration a0 (use -gravity to include gravity).
template <class S, class VecQd, class VecQdd>
void rneaForwardPass(const RobotModel& model, RobotDataTpl<S>& d, const VecQd& qd,
                     const VecQdd& qdd, const Vec3<S>& a0) {
  Vec3<S> w_p = Vec3<S>::Zero(), wd_p = Vec3<S>::Zero(), a_p = a0, p_p = Vec3<S>::Zero();
  for (int k = 0; k < model.nq(); ++k) {
    const Vec3<S> r = d.p_link[k] - p_p;
    const Vec3<S>& z = d.axis[k];
    const S qdk = S(qd(k));
    const S qddk = S(qdd(k));
    Vec3<S> a = a_p + wd_p.cross(r) + w_p.cross(w_p.cross(r));
    if (model.joints[static_cast<std::size_t>(k)].type == JointType::kRevolute) {
      d.w[k] = w_p + z * qdk;
      d.wd[k] = wd_p + z * qddk + w_p.cross(z) * qdk;
    } else {
      d.w[k] = w_p;
      d.wd[k] = wd_p;
      a += S(2) * w_p.cross(z) * qdk + z * qddk;
    }
    d.a[k] = a;
    w_p = d.w[k];
    wd_p = d.wd[k];
    a_p = d.a[k];
    p_p = d.p_link[k];
  }
}

/// Inverse dynamics tau = B(q) qdd + N(q, qd) qd + gravity_scale * g_q(q) by the recursive
/// Newton-Euler algorithm (after forwardKinematics); result in d.tau. g_q includes the links'
/// buoyancy (RobotModel::fluid_density, Link::buoyancy_volume): each link's weight m_l gravity
/// at its centre of mass and its buoyancy -rho V_l gravity at its centre of buoyancy b_l,
///   g_q = -sum_l (Jv_l(c_l)^T m_l - Jv_l(b_l)^T rho V_l) gravity     (docs/model.md, "Buoyancy").
template <class S, class VecQd, class VecQdd>
void rnea(const RobotModel& model, RobotDataTpl<S>& d, const VecQd& qd, const VecQdd& qdd,
          double gravity_scale = 1.0) {
  const int n = model.nq();
  rneaForwardPass(model, d, qd, qdd, Vec3<S>((-gravity_scale * model.gravity).template cast<S>()));
  Vec3<S> f_c = Vec3<S>::Zero(), n_c = Vec3<S>::Zero(), p_c = Vec3<S>::Zero();
  d.tau.resize(n);
  for (int k = n - 1; k >= 0; --k) {
    const Link& ln = model.links[static_cast<std::size_t>(k)];
    const Vec3<S> rc = d.p_com[k] - d.p_link[k];
    const Vec3<S> ac = d.a[k] + d.wd[k].cross(rc) + d.w[k].cross(d.w[k].cross(rc));
    const Mat3<S> I_W = d.R_link[k] * ln.inertia.template cast<S>() * d.R_link[k].transpose();
    const Vec3<S> F = S(ln.mass) * ac;
    const Vec3<S> N = I_W * d.wd[k] + d.w[k].cross(I_W * d.w[k]);
    d.f[k] = F + f_c;
    d.n[k] = N + n_c + rc.cross(F);
    if (k < n - 1) d.n[k] += (p_c - d.p_link[k]).cross(f_c);
    const double mb = gravity_scale * model.buoyantMass(k);
    if (mb != 0.0) {
      // buoyancy -rho V gravity at the centre of buoyancy: the joints carry rho V gravity less
      const Vec3<S> Fb = (mb * model.gravity).template cast<S>();
      const Vec3<S> rb = d.R_link[k] * ln.buoyancy_center.template cast<S>();
      d.f[k] += Fb;
      d.n[k] += rb.cross(Fb);
    }
    d.tau(k) = model.joints[static_cast<std::size_t>(k)].type == JointType::kRevolute
                   ? d.axis[k].dot(d.n[k])
                   : d.axis[k].dot(d.f[k]);
    f_c = d.f[k];
    n_c = d.n[k];
    p_c = d.p_link[k];
  }
}

/// Joint-space inertia B(q) by the composite-rigid-body algorithm (after forwardKinematics),
/// in world axes about the robot's centre of mass o (about the world origin, far from the robot,
/// the inertia terms would cancel): with s_k = [w_k; v_k] the unit motion of joint k (revolute:
/// [z_k; (p_k - o) x z_k], prismatic: [0; z_k]) and the composite body of links k..n-1 of mass
/// M_k, first moment h_k = sum m_l c_l and rotational inertia J_k = sum (I_l + m_l (|c_l|^2 I -
/// c_l c_l^T)) about o (c_l = p_com,l - o),
///   B_ij = w_i . (J_j w_j + h_j x v_j) + v_i . (M_j v_j + w_j x h_j),  i <= j.
/// Cross-checked against computeMassMatrixRnea and computeMassMatrixFromJacobians (tests).
template <class S>
void computeMassMatrix(const RobotModel& model, RobotDataTpl<S>& d) {
  const int n = model.nq();
  d.B.resize(n, n);
  S M = S(0);
  Vec3<S> o = Vec3<S>::Zero();
  for (int l = 0; l < n; ++l) {
    const S m = S(model.links[static_cast<std::size_t>(l)].mass);
    M += m;
    o += m * d.p_com[l];
  }
  if (value(M) > 0.0) o /= M;
  std::array<Vec3<S>, kMaxJoints> w, v;
  for (int k = 0; k < n; ++k) {
    if (model.joints[static_cast<std::size_t>(k)].type == JointType::kRevolute) {
      w[k] = d.axis[k];
      v[k] = (d.p_link[k] - o).cross(d.axis[k]);
    } else {
      w[k].setZero();
      v[k] = d.axis[k];
    }
  }
  M = S(0);
  Vec3<S> h = Vec3<S>::Zero();
  Mat3<S> J = Mat3<S>::Zero();
  for (int j = n - 1; j >= 0; --j) {
    const Link& ln = model.links[static_cast<std::size_t>(j)];
    const S m = S(ln.mass);
    const Vec3<S> c = d.p_com[j] - o;
    M += m;
    h += m * c;
    J += d.R_link[j] * ln.inertia.template cast<S>() * d.R_link[j].transpose();
    J += m * (c.squaredNorm() * Mat3<S>::Identity() - c * c.transpose());
    const Vec3<S> Fa = J * w[j] + h.cross(v[j]);
    const Vec3<S> Fl = M * v[j] + w[j].cross(h);
    for (int i = 0; i <= j; ++i) {
      const S b = w[i].dot(Fa) + v[i].dot(Fl);
      d.B(i, j) = b;
      d.B(j, i) = b;
    }
  }
}

/// Joint-space inertia B(q) column by column from the recursive Newton-Euler algorithm
/// (B e_k = RNEA(q, 0, e_k) without gravity): the reference computeMassMatrix is tested against.
template <class S>
void computeMassMatrixRnea(const RobotModel& model, RobotDataTpl<S>& d) {
  const int n = model.nq();
  d.B.resize(n, n);
  const VecJ<S> zero = VecJ<S>::Zero(n);
  VecJ<S> unit = VecJ<S>::Zero(n);
  for (int k = 0; k < n; ++k) {
    unit(k) = S(1);
    rnea(model, d, zero, unit, 0.0);
    d.B.col(k) = d.tau;
    unit(k) = S(0);
  }
  d.B = (S(0.5) * (d.B + d.B.transpose())).eval();
}

/// d/dt(J) qdot: classical acceleration of the end-effector at qddot = 0, no gravity
/// (after forwardKinematics).
template <class S, class VecQd>
void computeJdotQdot(const RobotModel& model, RobotDataTpl<S>& d, const VecQd& qd) {
  const int n = model.nq();
  const VecJ<S> zero = VecJ<S>::Zero(n);
  rneaForwardPass(model, d, qd, zero, Vec3<S>(Vec3<S>::Zero()));
  const Vec3<S> r = d.p_E - d.p_link[n - 1];
  d.Jdot_qdot6.template head<3>() =
      d.a[n - 1] + d.wd[n - 1].cross(r) + d.w[n - 1].cross(d.w[n - 1].cross(r));
  d.Jdot_qdot6.template tail<3>() = d.wd[n - 1];
  d.Jdot_qdot.resize(model.m());
  for (int r2 = 0; r2 < model.m(); ++r2) d.Jdot_qdot(r2) = d.Jdot_qdot6(model.taskRow(r2));
}

/// Everything the agent's own dynamics needs at (q, qd): kinematics, J, J' qd, B, bias h,
/// gravity g_q, and the task-space terms M_i, C_i v_i, g_i of eq. (manipulator task space
/// dynamics):
///   M_i = (J B^-1 J^T)^-1,  C_i v_i = M_i (J B^-1 N qd - Jdot qd),  g_i = M_i J B^-1 g_q.
template <class S, class VecQ, class VecQd>
void computeAgentTerms(const RobotModel& model, RobotDataTpl<S>& d, const VecQ& q,
                       const VecQd& qd) {
  const int n = model.nq();
  forwardKinematics(model, d, q);
  computeJacobian(model, d);
  computeMassMatrix(model, d);
  const VecJ<S> zero = VecJ<S>::Zero(n);
  const VecJ<S> qd_s = qd.template cast<S>();
  rnea(model, d, zero, zero, 1.0);
  d.g_q = d.tau;
  rnea(model, d, qd_s, zero, 1.0);
  d.h = d.tau;
  computeJdotQdot(model, d, qd_s);
  const Eigen::LLT<MatJJ<S>> llt_B(d.B);
  d.Binv_JT = llt_B.solve(d.J.transpose());
  const MatTT<S> Lambda_inv = d.J * d.Binv_JT;
  const Eigen::LLT<MatTT<S>> llt_L(Lambda_inv);
  d.M = llt_L.solve(MatTT<S>::Identity(model.m(), model.m()));
  const VecJ<S> Nqd = d.h - d.g_q;
  d.Cv = d.M * (d.Binv_JT.transpose() * Nqd - d.Jdot_qdot);
  d.g = d.M * (d.Binv_JT.transpose() * d.g_q);
}

/// Joint-space input of a task-space wrench, eq. (tau and u): tau_i = J_i^T u_i (after
/// computeJacobian). The null-space term tau_bar_i of over-actuated agents: nullSpaceTorque.
template <class S, class VecU>
VecJ<S> jointTorque(const RobotDataTpl<S>& d, const VecU& u) {
  return d.J.transpose() * u.template cast<S>();
}

/// The null-space acceleration a_N = K_N qd + K_P P_J e of the robot's null-space controller
/// (RobotModel::nullspace_damping, nullspace_stiffness, nullspace_posture): e = q - q_ref on the
/// arm joints only (0 elsewhere), P_J = I - J^T (J J^T)^-1 J the orthogonal projector onto the
/// null space of the task Jacobian J (after computeJacobian). Projected so, the posture term
/// acts in the null space through the symmetric stiffness K_P Z^T S^T S Z (Z a basis of that
/// null space, S the arm rows): with the end effector held, it pulls the arm towards its posture.
/// Unprojected (a_N = K_N qd + K_P e), the controller's inertia-weighted projection made that
/// stiffness (Z^T B Z)^-1 Z^T B S^T S Z, which for the floating-base preset has a negative
/// eigenvalue (-0.084 K_P at aerial_team.yaml's start): the arm drifted away from its posture
/// into a joint limit (docs/model.md, "Over-actuated agents").
template <class S, class VecQ, class VecQd>
VecJ<S> nullSpaceAcceleration(const RobotModel& model, const MatTJ<S>& J, const VecQ& q,
                              const VecQd& qd) {
  VecJ<S> a = S(model.nullspace_damping) * qd.template cast<S>();
  if (model.nullspace_posture.size() != model.nq() || model.nullspace_stiffness == 0.0) return a;
  VecJ<S> e = VecJ<S>::Zero(model.nq());
  for (int k : model.arm_joints)
    e(k) = S(model.nullspace_stiffness) * (S(q(k)) - S(model.nullspace_posture(k)));
  const MatTT<S> JJt = J * J.transpose();
  const VecT<S> y = JJt.llt().solve(VecT<S>(J * e));
  a += e - J.transpose() * y;
  return a;
}

/// The null-space term tau_bar_i of eq. (tau and u) for an over-actuated robot (n_i > m), after
/// computeAgentTerms at (q, qd): the robot's null-space controller
///   tau_bar = (I - J^T Jbar^T) (h - B a_N),  Jbar = B^-1 J^T M_i,  a_N = nullSpaceAcceleration:
/// no end-effector force or acceleration (J B^-1 tau_bar = 0), gravity and Coriolis forces
/// cancelled in the null space, the null-space motion damped and the arm held near its posture.
/// Zero when n_i = m.
template <class S, class VecQ, class VecQd>
VecJ<S> nullSpaceTorque(const RobotModel& model, const RobotDataTpl<S>& d, const VecQ& q,
                        const VecQd& qd) {
  const int n = model.nq();
  if (n <= model.m()) return VecJ<S>::Zero(n);
  const VecJ<S> w = d.h - d.B * nullSpaceAcceleration<S>(model, d.J, q, qd);
  const VecT<S> f = d.M * VecT<S>(d.Binv_JT.transpose() * w);
  return w - d.J.transpose() * f;
}

/// Problem 1's joint-space inputs (Section 4, the set U_i, eq. tau and u) at (q, qd) with the
/// task-space input u, applied one sampling period h after u_prev:
///   tau     = J^T u + tau_bar                    (tau_bar: nullSpaceTorque when n_i > m)
///   tau_dot = Jdot^T u + J^T (u - u_prev) / h    (the paper's Jdot^T u + J^T u_dot, with u_dot
///                                                the input's rate over the period)
/// The rate is the paper's, of the task-space part: the null-space term's own rate is not in
/// it. After computeAgentTerms at (q, qd) when n_i > m, else after forwardKinematics and
/// computeJacobian.
template <class S, class VecQ, class VecQd, class VecU, class VecUp>
void jointInputs(const RobotModel& model, const RobotDataTpl<S>& d, const VecQ& q, const VecQd& qd,
                 const VecU& u, const VecUp& u_prev, double h, VecJ<S>& tau, VecJ<S>& tau_dot) {
  const int n = model.nq();
  tau = d.J.transpose() * u;
  if (n > model.m()) tau += nullSpaceTorque(model, d, q, qd);
  Mat6J<S> Jdot6;
  computeJacobianDot(model, d, qd, Jdot6);
  tau_dot.resize(n);
  for (int k = 0; k < n; ++k) {
    S v = S(0);
    for (int r = 0; r < model.m(); ++r)
      v += Jdot6(model.taskRow(r), k) * u(r) + d.J(r, k) * (u(r) - u_prev(r)) * S(1.0 / h);
    tau_dot(k) = v;
  }
}

/// The joint input rows the OCPs impose per stage (Problem 1's U_i, Section 4): at the stage's
/// state x = [q; qd] with its input u and the previous stage's u_prev, tau(x, u) for every joint
/// with a finite effort_limit, then tau(x, u_prev) for the same joints (the previous interval's
/// end), then tau_dot(x, u, u_prev) for every joint with a finite effort_rate_limit
/// (jointInputs). Computes the kinematics (and the agent terms when n_i > m) into d. Writes
/// countJointInputRows(model) values into out.
template <class S, class VecX_, class VecU, class VecUp>
void jointInputRows(const RobotModel& model, RobotDataTpl<S>& d, const VecX_& x, const VecU& u,
                    const VecUp& u_prev, double h, S* out) {
  const int n = model.nq();
  const VecJ<S> q = x.head(n), qd = x.tail(n);
  if (n > model.m()) {
    computeAgentTerms(model, d, q, qd);  // the null-space torque needs B, h, M
  } else {
    forwardKinematics(model, d, q);
    computeJacobian(model, d);
  }
  VecJ<S> tau, tau_dot;
  jointInputs(model, d, q, qd, u, u_prev, h, tau, tau_dot);
  // the previous input at the same state: the same null-space term
  const VecT<S> du = u - u_prev;
  const VecJ<S> tau_end = tau - d.J.transpose() * du;
  int p = 0;
  for (int k = 0; k < n; ++k)
    if (std::isfinite(model.joints[static_cast<std::size_t>(k)].effort_limit)) out[p++] = tau(k);
  for (int k = 0; k < n; ++k)
    if (std::isfinite(model.joints[static_cast<std::size_t>(k)].effort_limit))
      out[p++] = tau_end(k);
  for (int k = 0; k < n; ++k)
    if (std::isfinite(model.joints[static_cast<std::size_t>(k)].effort_rate_limit))
      out[p++] = tau_dot(k);
}

/// The number of jointInputRows of a robot: 2 per finite effort_limit, 1 per finite
/// effort_rate_limit.
inline int countJointInputRows(const RobotModel& model) {
  int n = 0;
  for (const Joint& j : model.joints)
    n += (std::isfinite(j.effort_limit) ? 2 : 0) + (std::isfinite(j.effort_rate_limit) ? 1 : 0);
  return n;
}

/// Bounds of the jointInputRows, tightened by (1 - margin); first_stage: the rows at x_0, where
/// tau(x_0, u_prev) is measured, not chosen, and stays unbounded.
inline void jointInputRowBounds(const RobotModel& model, double margin, bool first_stage,
                                double* lo, double* hi) {
  const double inf = std::numeric_limits<double>::infinity();
  const double s = 1.0 - margin;
  int p = 0;
  for (int pass = 0; pass < 2; ++pass)
    for (const Joint& j : model.joints)
      if (std::isfinite(j.effort_limit)) {
        const bool free = pass == 1 && first_stage;
        lo[p] = free ? -inf : -s * j.effort_limit;
        hi[p++] = free ? inf : s * j.effort_limit;
      }
  for (const Joint& j : model.joints)
    if (std::isfinite(j.effort_rate_limit)) {
      lo[p] = -s * j.effort_rate_limit;
      hi[p++] = s * j.effort_rate_limit;
    }
}

/// Kinetic energy 1/2 qd^T B qd (after computeMassMatrix).
template <class S, class VecQd>
S kineticEnergy(const RobotDataTpl<S>& d, const VecQd& qd) {
  return S(0.5) * qd.dot(d.B * qd);
}

/// Potential energy -sum_l (m_l gravity . p_WCl - rho V_l gravity . p_WBl) of weight and
/// buoyancy (B_l the centre of buoyancy; after forwardKinematics): g_q is its gradient.
template <class S>
S potentialEnergy(const RobotModel& model, const RobotDataTpl<S>& d) {
  S e = S(0);
  const Vec3<S> g = model.gravity.template cast<S>();
  for (int l = 0; l < model.nq(); ++l) {
    const Link& ln = model.links[static_cast<std::size_t>(l)];
    e -= S(ln.mass) * g.dot(d.p_com[l]);
    const double mb = model.buoyantMass(l);
    if (mb != 0.0)
      e += S(mb) * g.dot(d.p_link[l] + d.R_link[l] * ln.buoyancy_center.template cast<S>());
  }
  return e;
}

/// Joint-space Coriolis matrix N(q, qd) from the Christoffel symbols of B, so that
/// dB/dt - 2N is skew-symmetric:  N_kj = sum_i 1/2 (dB_kj/dq_i + dB_ki/dq_j - dB_ij/dq_k) qd_i.
/// `ad` is a workspace for the derivative of B (exact, forward-mode AD).
void coriolisMatrix(const RobotModel& model, RobotDataTpl<AD>& ad, const VecJ<double>& q,
                    const VecJ<double>& qd, MatJJ<double>& N);

}  // namespace cotrans
