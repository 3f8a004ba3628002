// Closed-form first derivatives of one agent's rigid-body terms (issue 20, "analytic
// derivatives"): the partial derivatives with respect to q and qdot of what computeAgentTerms
// (robot_algorithms.hpp) writes, in doubles: g_q, h = N qdot + g_q, B, J, Jdot qdot of eq.
// (manipulator joint space dynamics) and eq. (diff_kinematics_2), and the task-space terms
// M_i, C_i v_i, g_i of eq. (manipulator task space dynamics).
//
// How (Carpentier and Mansard, "Analytical Derivatives of Rigid Body Dynamics Algorithms",
// RSS 2018): every spatial quantity is expressed in world axes about one point o fixed for the
// evaluation (the robot's centre of mass at q), so that a change of q_j moves every body k >= j
// rigidly by the twist S_j of joint j and nothing else: dS_k/dq_j = S_j x S_k and
// dI_k/dq_j = S_j x* I_k - I_k S_j x for k >= j, zero for k < j. The recursive Newton-Euler
// algorithm in these coordinates (v_k = v_{k-1} + S_k qd_k, a_k = a_{k-1} + v_k x S_k qd_k,
// f_k = I_k a_k + v_k x* I_k v_k, F_k = sum_{l>=k} f_l, tau_k = S_k^T F_k, at qdd = 0) is then
// differentiated in closed form, direction by direction: O(n^2) for d h/dq, d h/dqd, d g_q/dq;
// d(Jdot qd) comes from the last body's v and a; dB/dq from B_ik = S_i^T I^C_k S_k (i <= k,
// I^C_k the composite inertia of bodies k..n-1) as in the paper's CRBA derivative; the task-space
// terms by matrix calculus (d(X^-1) = -X^-1 dX X^-1).
//
// The OCPs' Jacobians of f~_i take the agent terms' derivatives from here
// (coupledDynamicsJacobianAnalytic, model/coupled_jacobian.hpp; the object and grasp part stays
// in Dual<8>). Tested against computeAgentTerms in Dual<8> and against central finite
// differences (tests/model/test_agent_terms_derivatives.cpp), and in f~_i's Jacobian against
// coupledDynamicsJacobian<Dual<8>> (tests/model/test_coupled_jacobian.cpp); docs/model.md,
// "Analytic derivatives of the agent terms".
#pragma once

#include <array>

#include "cotrans/common/types.hpp"
#include "cotrans/model/robot.hpp"
#include "cotrans/model/robot_algorithms.hpp"

namespace cotrans {

/// Spatial motion or force vector [angular; linear] in world axes about the point o.
using Spatial = Eigen::Matrix<double, 6, 1>;

/// A rigid body's (or a composite's) spatial inertia about o in world axes: mass m, first moment
/// h = m (c - o), rotational inertia Jo about o.
struct SpatialInertia {
  double m = 0.0;
  Eigen::Vector3d h = Eigen::Vector3d::Zero();
  Eigen::Matrix3d Jo = Eigen::Matrix3d::Zero();
};

/// The partial derivatives of the agent terms at (q, qd), all columns by joint: column j of a
/// "d/dq" matrix is the derivative with respect to q_j, of a "d/dqd" one with respect to qd_j.
/// Build once from the model (every buffer is inline: computeAgentTermsDerivatives does not
/// allocate). Derivatives not listed are zero: d g_q/dqd, dB/dqd, dJ/dqd, dM/dqd, dg/dqd.
struct AgentTermsDerivatives {
  explicit AgentTermsDerivatives(const RobotModel& model) { resize(model.nq(), model.m()); }
  void resize(int n, int m);

  MatJJ<double> dg_q_dq;                              ///< d g_q / dq (n x n)
  MatJJ<double> dh_dq;                                ///< d h / dq (n x n), h = N qd + g_q
  MatJJ<double> dh_dqd;                               ///< d h / dqd (n x n)
  std::array<MatJJ<double>, kMaxJoints> dB_dq;        ///< [j]: dB / dq_j (n x n)
  std::array<MatTJ<double>, kMaxJoints> dJ_dq;        ///< [j]: dJ / dq_j (task rows, m x n)
  MatTJ<double> dJdot_qdot_dq;                        ///< d(Jdot qd) / dq (m x n)
  MatTJ<double> dJdot_qdot_dqd;                       ///< d(Jdot qd) / dqd (m x n)
  std::array<MatTT<double>, kMaxJoints> dM_dq;        ///< [j]: dM_i / dq_j (m x m)
  MatTJ<double> dCv_dq;                               ///< d(C_i v_i) / dq (m x n)
  MatTJ<double> dCv_dqd;                              ///< d(C_i v_i) / dqd (m x n)
  MatTJ<double> dg_dq;                                ///< d g_i / dq (m x n)
  std::array<MatJT<double>, kMaxJoints> dBinv_JT_dq;  ///< [j]: d(B^-1 J^T) / dq_j (n x m)

  /// Workspace of one evaluation (world axes about o); read by the tests for the values.
  struct Work {
    Eigen::Vector3d o = Eigen::Vector3d::Zero();
    std::array<Spatial, kMaxJoints> S;          ///< joint motion subspaces S_k
    std::array<SpatialInertia, kMaxJoints> I;   ///< link inertias I_k
    std::array<SpatialInertia, kMaxJoints> Ic;  ///< composite inertias of links k..n-1
    std::array<Spatial, kMaxJoints> v;          ///< body velocities v_k
    std::array<Spatial, kMaxJoints> c;          ///< velocity-product accelerations (no gravity)
    std::array<Spatial, kMaxJoints> f;          ///< body forces of h (gravity included)
    std::array<Spatial, kMaxJoints> Iv;         ///< momenta I_k v_k
    std::array<Spatial, kMaxJoints> Ia;         ///< I_k a_k (a_k = a0 + c_k)
    std::array<Spatial, kMaxJoints> F;          ///< F_k = sum_{l>=k} f_l (tau_k = S_k^T F_k = h_k)
    std::array<Spatial, kMaxJoints> Fg;         ///< the same for g_q (qd = 0)
    std::array<Spatial, kMaxJoints> df;         ///< one direction's df_k
    Spatial a0 = Spatial::Zero();               ///< base acceleration [0; -gravity]
    MatJJ<double> L;                            ///< Cholesky factor of B (B = L L^T)
    VecJ<double> Binv_N, Binv_g;                ///< B^-1 (h - g_q), B^-1 g_q
    MatJT<double> G;  ///< B^-1 J^T M_i (the dynamically consistent inverse Jbar)
    MatTJ<double> P;  ///< M_i dJ/dq_j
    MatTT<double> K;  ///< M_i dJ/dq_j Jbar
    MatJT<double> H;  ///< dB/dq_j Jbar
    VecJ<double> t;   ///< a joint-space temporary

    /// buoyancy of link k as a negative point mass -rho V at its centre of buoyancy (gravity
    /// terms only: no inertia), the composites of I_k + Ib_k over links k..n-1, and the
    /// buoyancy forces fb_k = Ib_k a0
    std::array<SpatialInertia, kMaxJoints> Ib;
    std::array<SpatialInertia, kMaxJoints> Igc;
    std::array<Spatial, kMaxJoints> fb;
  } w;
};

/// The derivatives at (q, qd) of every term computeAgentTerms writes, after computeAgentTerms(
/// model, d, q, qd) in doubles (d is read only). No heap allocation.
///   h, g_q:      the RNEA derivatives (header comment), at qdd = 0; buoyancy enters as a
///                negative point mass at the centre of buoyancy that feels gravity only;
///   J, Jdot qd:  J's columns [nu_k + omega_k x r_E; omega_k] (r_E = p_E - o) and the classical
///                acceleration of E, a'_o + alpha x r_E + omega x (v_o + omega x r_E),
///                differentiated with dp_E/dq_j = nu_j + omega_j x r_E;
///   B:           dB_ik/dq_j = S_i^T (S_j x* I^C_k S_k) for i < j <= k, S_i^T (S_j x* I^C_j S_k -
///                I^C_j (S_j x S_k)) for i <= k < j, 0 for j <= i <= k (and symmetric);
///   M_i:         dM = -M d(Lambda^-1) M, d(Lambda^-1) = dJ A + A^T dJ^T - A^T dB A, A = B^-1 J^T,
///                so dM = -(K + K^T) + Jbar^T dB Jbar with Jbar = A M, K = M dJ Jbar;
///   C_i v_i:     d(M (A^T N qd - Jdot qd)) with dA^T x = dJ B^-1 x - A^T dB B^-1 x:
///                dM u + M dJ B^-1 N qd - Jbar^T (dB B^-1 N qd - d(N qd)) - M d(Jdot qd);
///   g_i:         d(M A^T g_q) likewise;
///   B^-1 J^T:    B^-1 (dJ^T - dB B^-1 J^T) (the null-space controller's Jbar = B^-1 J^T M_i,
///                nullSpaceControlled, coupled.hpp): for n_i > m only, left zero for n_i = m.
void computeAgentTermsDerivatives(const RobotModel& model, const RobotData& d,
                                  const VecJ<double>& q, const VecJ<double>& qd,
                                  AgentTermsDerivatives& out);

}  // namespace cotrans
