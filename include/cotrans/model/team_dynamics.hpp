// The closed-chain forward dynamics of the team (see team.hpp for the equations), templated on
// the scalar so that the centralized NMPC can differentiate it exactly (forward-mode AD). The
// plant (teamForwardDynamics) is the double instance.
#pragma once

#include <algorithm>
#include <cstddef>
#include <type_traits>
#include <vector>

#include <Eigen/Cholesky>

#include "cotrans/model/team_model.hpp"

namespace cotrans {

template <class S>
struct TeamDynamicsDataTpl {
  TeamDynamicsDataTpl() = default;
  explicit TeamDynamicsDataTpl(const TeamModel& model) {
    for (const RobotModel& r : model.robots) {
      robot.emplace_back(r);
      grasp.emplace_back();
      lambda.emplace_back(VecT<S>::Zero(r.m()));
      J_Oi.emplace_back(MatTT<S>::Zero(r.m(), r.m()));
    }
  }
  std::vector<RobotDataTpl<S>> robot;
  std::vector<GraspKinematicsTpl<S>> grasp;
  std::vector<VecT<S>> lambda;  ///< grasp wrenches lambda_i (task space)
  std::vector<MatTT<S>> J_Oi;   ///< about the common object pose
  VecT<S> vdot_O;
  Vec3<S> p_O;
  Mat3<S> R_O;
  VecT<S> v_O;
};

/// x = A^-1 b for a symmetric positive definite A. For AD scalars the derivative is propagated
/// explicitly, dx = A^-1 (db - dA x), with one Cholesky factorization of the values: Eigen's
/// LLT on AutoDiffScalar entries whose derivative vectors have different sizes (constants next
/// to seeded entries, as in M_O + sum J^T M J) returned wrong derivatives.
template <class MatA, class VecB>
auto spdSolve(const MatA& A, const VecB& b) {
  using S = typename MatA::Scalar;
  using Vec = Eigen::Matrix<S, Eigen::Dynamic, 1, 0, MatA::MaxRowsAtCompileTime, 1>;
  if constexpr (std::is_same_v<S, double>) {
    return Vec(A.llt().solve(b));
  } else {
    const Eigen::Index n = A.rows();
    Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, MatA::MaxRowsAtCompileTime,
                  MatA::MaxRowsAtCompileTime>
        Av(n, n);
    Eigen::Matrix<double, Eigen::Dynamic, 1, 0, MatA::MaxRowsAtCompileTime, 1> bv(n);
    Eigen::Index nd = 0;
    for (Eigen::Index r = 0; r < n; ++r) {
      bv(r) = b(r).value();
      nd = std::max(nd, b(r).derivatives().size());
      for (Eigen::Index c = 0; c < n; ++c) {
        Av(r, c) = A(r, c).value();
        nd = std::max(nd, A(r, c).derivatives().size());
      }
    }
    const Eigen::LLT<decltype(Av)> llt(Av);
    const auto xv = llt.solve(bv).eval();
    Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, MatA::MaxRowsAtCompileTime, kMaxDer>
        rhs = Eigen::MatrixXd::Zero(n, nd);
    for (Eigen::Index r = 0; r < n; ++r) {
      if (b(r).derivatives().size() == nd) rhs.row(r) += b(r).derivatives().transpose();
      for (Eigen::Index c = 0; c < n; ++c)
        if (A(r, c).derivatives().size() == nd)
          rhs.row(r) -= xv(c) * A(r, c).derivatives().transpose();
    }
    const auto dx = llt.solve(rhs).eval();
    Vec x(n);
    for (Eigen::Index r = 0; r < n; ++r) {
      x(r).value() = xv(r);
      x(r).derivatives() = dx.row(r).transpose();
    }
    return x;
  }
}

/// How the input vector of teamAccelerations is read.
enum class TeamInput {
  kJointTorques,  ///< tau = [tau_1; ...; tau_N] (dim sum n_i)
  /// u = [u_1; ...; u_N] (dim N m), tau_i = J_i(q_i)^T u_i + tau_bar_i, eq. (tau and u), with
  /// tau_bar_i the null-space controller of an over-actuated robot (nullSpaceTorque; 0 if n_i = m)
  kTaskWrenches
};

/// The joint torque of a passive robot, the robot of a dead agent after a leader failover
/// (docs/controllers.md, "Leader failover"), after computeAgentTerms at (q, qd): its drives
/// compensate its own gravity and brake it, tau_p = J^T g_p + tau_bar_p - D_p qd (the task-space
/// gravity wrench g_p and, for an over-actuated robot, its null-space controller, which cancels
/// gravity in the null space: together the whole joint-space gravity g_q when n = m; D_p =
/// RobotModel::passive_damping). No input of an agent: the robot holds its own weight and is
/// carried by the live agents as inertia and damping (PassiveLoad).
template <class S, class VecQ, class VecQd>
VecJ<S> passiveTorque(const RobotModel& model, const RobotDataTpl<S>& d, const VecQ& q,
                      const VecQd& qd) {
  VecJ<S> tau = d.J.transpose() * d.g;
  if (model.nq() > model.m()) tau += nullSpaceTorque(model, d, q, qd);
  tau -= S(model.passive_damping) * qd.template cast<S>();
  return tau;
}

/// xdot of x = [q_1; qd_1; ...; q_N; qd_N]. No check for finiteness (see teamForwardDynamics).
/// `joint_damping` c >= 0 adds the viscous torque -c qd_i to every agent's input torque.
/// `passive` (optional, one flag per agent): a flagged robot ignores its input and applies its
/// passive torque (passiveTorque), minus the same damping.
template <class S, class VecXs, class VecIn, class VecOut>
void teamAccelerations(const TeamModel& model, TeamDynamicsDataTpl<S>& d, const VecXs& x,
                       const VecIn& input, TeamInput kind, VecOut& xdot, double joint_damping = 0.0,
                       const std::vector<char>* passive = nullptr) {
  const int N = model.agents();
  const int m = model.m();
  for (int i = 0; i < N; ++i) {
    const auto ui = static_cast<std::size_t>(i);
    const RobotModel& r = model.robots[ui];
    const int n = r.nq();
    const int off = model.stateOffset(i);
    const VecJ<S> q = x.segment(off, n);
    const VecJ<S> qd = x.segment(off + n, n);
    computeAgentTerms(r, d.robot[ui], q, qd);
    computeGraspKinematics(r, model.object, model.grasps[ui], d.robot[ui], qd, d.grasp[ui]);
  }
  d.p_O = d.grasp[0].p_O;
  d.R_O = d.grasp[0].R_O;
  d.v_O = d.grasp[0].v_O;
  const std::vector<TaskComponent>& task = model.object.task;
  const Vec6<S> v6 = expandRows<S>(task, d.v_O);
  const Vec3<S> w = v6.template tail<3>();
  MatTT<S> Mtot = objectInertia<S>(model.object, d.R_O);
  VecT<S> rhs = -objectBias<S>(model.object, d.R_O, d.v_O) - objectGravity<S>(model.object);
  std::vector<VecT<S>>& a = d.lambda;  // holds a_i first, lambda_i afterwards
  auto tauOf = [&](int i) -> VecJ<S> {
    const auto ui = static_cast<std::size_t>(i);
    const int n = model.robots[ui].nq();
    if (passive != nullptr && ui < passive->size() && (*passive)[ui] != 0) {
      VecJ<S> tau =
          passiveTorque(model.robots[ui], d.robot[ui], VecJ<S>(x.segment(model.stateOffset(i), n)),
                        VecJ<S>(x.segment(model.stateOffset(i) + n, n)));
      if (joint_damping != 0.0) tau -= S(joint_damping) * x.segment(model.stateOffset(i) + n, n);
      return tau;
    }
    VecJ<S> tau = kind == TeamInput::kJointTorques
                      ? VecJ<S>(input.segment(model.inputOffset(i), n))
                      : VecJ<S>(d.robot[ui].J.transpose() * VecT<S>(input.segment(i * m, m)));
    // over-actuated robots: the null-space controller tau_bar_i (nullSpaceTorque)
    if (kind == TeamInput::kTaskWrenches && n > m)
      tau += nullSpaceTorque(model.robots[ui], d.robot[ui],
                             VecJ<S>(x.segment(model.stateOffset(i), n)),
                             VecJ<S>(x.segment(model.stateOffset(i) + n, n)));
    if (joint_damping != 0.0) tau -= S(joint_damping) * x.segment(model.stateOffset(i) + n, n);
    return tau;
  };
  for (int i = 0; i < N; ++i) {
    const auto ui = static_cast<std::size_t>(i);
    const RobotDataTpl<S>& rd = d.robot[ui];
    // J_Oi about the common object pose: r_i = p_O - p_Ei
    const Vec3<S> r_EO = d.p_O - rd.p_E;
    Mat6<S> J6 = Mat6<S>::Identity();
    J6.template topRightCorner<3, 3>() = skew<S>(r_EO);
    d.J_Oi[ui] = selectBlock<S>(task, J6);
    // d/dt(J_Oi) v_O = [omega x (omega x p_{E/O}); 0]
    Vec6<S> jd = Vec6<S>::Zero();
    jd.template head<3>() = w.cross(w.cross(Vec3<S>(-r_EO)));
    const VecJ<S> tau_h = tauOf(i) - rd.h;
    a[ui] = rd.Binv_JT.transpose() * tau_h + rd.Jdot_qdot - selectRows<S>(task, jd);
    Mtot += d.J_Oi[ui].transpose() * rd.M * d.J_Oi[ui];
    rhs += d.J_Oi[ui].transpose() * (rd.M * a[ui]);
  }
  d.vdot_O = spdSolve(Mtot, rhs);
  xdot.resize(x.size());
  for (int i = 0; i < N; ++i) {
    const auto ui = static_cast<std::size_t>(i);
    const RobotDataTpl<S>& rd = d.robot[ui];
    const int n = model.robots[ui].nq();
    const int off = model.stateOffset(i);
    d.lambda[ui] = rd.M * (a[ui] - d.J_Oi[ui] * d.vdot_O);
    const VecJ<S> rhs_q = tauOf(i) - rd.h - rd.J.transpose() * d.lambda[ui];
    xdot.segment(off, n) = x.segment(off + n, n);
    xdot.segment(off + n, n) = spdSolve(rd.B, rhs_q);
  }
}

}  // namespace cotrans
