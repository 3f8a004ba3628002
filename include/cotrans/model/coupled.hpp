// Each agent's own model of the coupled object-agent dynamics, paper eqs. (coupled dynamics 2)
// and (main_system):
//   M~_i qdd + C~_i qd + g~_i = J_Oi^T u_i,
//   M~_i  = c_i M_O J_iO J_i + J_Oi^T M_i J_i   (M_O + M_L with passive robots: PassiveLoad)
//   C~_i qd = J_Oi^T (M_i Jdot_i qd + C_i v_i) + c_i M_O (J_iO Jdot_i qd + Jdot_iO v_i)
//             + c_i C_O v_O
//   g~_i  = c_i g_O + J_Oi^T g_i                 (+ c_i b_L with passive robots)
//   xdot_i = f~_i(x_i, u_i) = [qd; M^_i (J_Oi^T u_i - C~_i qd - g~_i)],
//   M^_i  = M~_i^T (M~_i M~_i^T)^-1  (right pseudo-inverse).
// Errata handled here (docs/paper-map.md): the paper's C~_i carries c_i C_O(x_O, v_O) without the
// factor J_iO J_i that maps qd to v_O, and writes M^_i = M~_i (M~_i M~_i^T)^-1, whose dimensions
// only work with the transpose.
#pragma once

#include <Eigen/QR>

#include "cotrans/model/grasp.hpp"

namespace cotrans {

/// The robots of dead agents carried with the object after a leader failover (not in the paper;
/// docs/controllers.md, "Leader failover"): their drives apply their passive torque
/// (passiveTorque, team_dynamics.hpp), and the object's dynamics, eq. (object dynamics_2), gains
/// their grasp wrenches J_Op^T lambda_p. With lambda_p eliminated as in the plant (team.hpp),
///   (M_O + M_L) vdot_O + C_O v_O + g_O + b_L = sum over live agents J_Oi^T lambda_i,
///   M_L = sum_p J_Op^T M_p J_Op,  b_L = -sum_p J_Op^T M_p a_p,
///   a_p = J_p B_p^-1 (tau_p - h_p) + Jdot_p qd_p - Jdot_Op v_O,
/// evaluated at the measured state of a sampling instant (passiveLoad, team.hpp) and held over the
/// horizon. Empty (the default): no passive robot, the paper's model.
struct PassiveLoad {
  MatTT<double> M_L;  ///< task-space inertia of the passive robots at the object
  VecT<double> b_L;   ///< their bias wrench at the object (velocity terms; 0 at rest)
  bool empty() const { return M_L.size() == 0; }
};

/// Agent i's controller model: its robot, the object, its grasp and its load share c_i.
struct CoupledAgentModel {
  RobotModel robot;
  ObjectModel object;
  Grasp grasp;
  double c = 1.0;  ///< load-sharing coefficient c_i, 0 < c_i < 1, sum over agents = 1
  /// The passive robots this agent carries a share c_i of with the object (empty: none).
  PassiveLoad load;
  int nq() const { return robot.nq(); }
  int m() const { return robot.m(); }
  int nx() const { return 2 * robot.nq(); }
};

template <class S>
struct CoupledAgentDataTpl {
  explicit CoupledAgentDataTpl(const CoupledAgentModel& model) : robot(model.robot) {}
  RobotDataTpl<S> robot;
  GraspKinematicsTpl<S> grasp;
  MatTT<S> M_O;
  VecT<S> CvO;  ///< C_O v_O
  VecT<S> g_O;
  MatTJ<S> Mt;    ///< M~_i
  VecT<S> Ctqd;   ///< C~_i qd
  VecT<S> gt;     ///< g~_i
  MatJT<S> Mhat;  ///< M^_i
  VecX<S> xdot;   ///< f~_i(x_i, u_i)
};
using CoupledAgentData = CoupledAgentDataTpl<double>;

/// u_g = J_Oi^{-T} g~_i: the task-space wrench that holds agent i and its share c_i of the object
/// against gravity, at the state computeCoupledTerms last evaluated `d` at (the braking input's
/// offset, agent/fallback.hpp, and the OCPs' input reference).
template <class S>
VecT<S> gravityCompensatingInput(const CoupledAgentDataTpl<S>& d) {
  return d.grasp.J_Oi.transpose().lu().solve(d.gt);
}

/// The object and grasp part of computeCoupledTerms: M~_i, C~_i qd, g~_i of eq. (coupled
/// dynamics 2) at qd from the agent terms already in d.robot (computeAgentTerms at (q, qd), or
/// the agent terms with analytic derivatives: coupledDynamicsJacobianAnalytic,
/// coupled_jacobian.hpp). Reads R_E, p_E, J, Jdot qd, M_i, C_i v_i, g_i of d.robot.
template <class S, class VecQd>
void computeCoupledTermsFromAgentTerms(const CoupledAgentModel& model, CoupledAgentDataTpl<S>& d,
                                       const VecQd& qd) {
  computeGraspKinematics(model.robot, model.object, model.grasp, d.robot, qd, d.grasp);
  const RobotDataTpl<S>& r = d.robot;
  const GraspKinematicsTpl<S>& k = d.grasp;
  const S c = S(model.c);
  d.M_O = objectInertia<S>(model.object, k.R_O);
  if (!model.load.empty()) d.M_O += model.load.M_L.template cast<S>();  // PassiveLoad
  d.CvO = objectBias<S>(model.object, k.R_O, k.v_O);
  d.g_O = objectGravity<S>(model.object);
  const MatTT<S> JOiT = k.J_Oi.transpose();
  d.Mt = c * d.M_O * k.J_iO * r.J + JOiT * r.M * r.J;
  d.Ctqd = JOiT * (r.M * r.Jdot_qdot + r.Cv) + c * d.M_O * (k.J_iO * r.Jdot_qdot + k.Jdot_iO_v) +
           c * d.CvO;
  d.gt = c * d.g_O + JOiT * r.g;
  if (!model.load.empty()) d.gt += c * model.load.b_L.template cast<S>();
}

/// M~_i, C~_i qd, g~_i at (q, qd) together with every robot and grasp term they use.
template <class S, class VecQ, class VecQd>
void computeCoupledTerms(const CoupledAgentModel& model, CoupledAgentDataTpl<S>& d, const VecQ& q,
                         const VecQd& qd) {
  computeAgentTerms(model.robot, d.robot, q, qd);
  computeCoupledTermsFromAgentTerms(model, d, qd);
}

/// Over-actuated agents (n_i > m): eq. (coupled dynamics 2) fixes only the task part J_i qdd of
/// the joint accelerations; the rest is set by the null-space term tau_bar_i of eq. (tau and u),
/// which the paper leaves open. The robot's null-space controller (nullSpaceTorque; the plants
/// apply it: team_dynamics.hpp, MujocoPlant) makes it
///   qdd = Jbar J (qdd* + a_N) - a_N,  Jbar = B^-1 J^T M_i (dynamically consistent),
/// with qdd* = M^_i (...) the paper's minimum-norm solution and a_N = nullSpaceAcceleration
/// (damping and the arm's posture): the same end-effector (and object) acceleration, and a
/// null-space motion that is damped and held near the posture instead of left to gravity. This
/// is what the robot under J^T u_i + tau_bar_i does in the plant, so the controller's model and
/// the plant agree in the null space too. Replaces d.xdot's acceleration part (after
/// coupledDynamics).
template <class S, class VecXi>
void nullSpaceControlled(const CoupledAgentModel& model, CoupledAgentDataTpl<S>& d,
                         const VecXi& x) {
  const int n = model.nq();
  const RobotDataTpl<S>& r = d.robot;
  const VecJ<S> aN = nullSpaceAcceleration<S>(model.robot, r.J, x.head(n), x.tail(n));
  const VecJ<S> qdd_star = d.xdot.tail(n);
  const VecT<S> task = r.J * VecJ<S>(qdd_star + aN);
  d.xdot.tail(n) = r.Binv_JT * VecT<S>(r.M * task) - aN;
}

/// The rest of coupledDynamics after computeCoupledTerms at x: M^_i and f~_i(x_i, u_i) of eq.
/// (main_system) into d.xdot, with the null-space controller when n_i > m.
template <class S, class VecXi, class VecU>
void coupledDynamicsFromTerms(const CoupledAgentModel& model, CoupledAgentDataTpl<S>& d,
                              const VecXi& x, const VecU& u) {
  const int n = model.nq();
  // M^ = M~^T (M~ M~^T)^-1 through a QR factorization of M~^T = Q R, M^ = Q R^-T: the same
  // matrix without squaring the condition number of M~
  const Eigen::HouseholderQR<MatJT<S>> qr(d.Mt.transpose());
  const int m = model.m();
  const MatTT<S> R = qr.matrixQR().topRows(m).template triangularView<Eigen::Upper>();
  const MatTT<S> Rinv_T =
      R.transpose().template triangularView<Eigen::Lower>().solve(MatTT<S>::Identity(m, m));
  MatJT<S> padded = MatJT<S>::Zero(n, m);
  padded.topRows(m) = Rinv_T;
  d.Mhat = qr.householderQ() * padded;
  const VecT<S> rhs = d.grasp.J_Oi.transpose() * u.template cast<S>() - d.Ctqd - d.gt;
  d.xdot.resize(2 * n);
  d.xdot.head(n) = x.tail(n).template cast<S>();
  d.xdot.tail(n) = d.Mhat * rhs;
  if (n > m) nullSpaceControlled(model, d, x);
}

/// f~_i(x_i, u_i) of eq. (main_system) into d.xdot; x = [q; qd] (dim 2 n_i), u dim m; for an
/// over-actuated agent with its null-space controller (nullSpaceControlled).
template <class S, class VecXi, class VecU>
void coupledDynamics(const CoupledAgentModel& model, CoupledAgentDataTpl<S>& d, const VecXi& x,
                     const VecU& u) {
  const int n = model.nq();
  computeCoupledTerms(model, d, x.head(n), x.tail(n));
  coupledDynamicsFromTerms(model, d, x, u);
}

/// Throws std::invalid_argument unless every load share satisfies 0 < c_i <= 1 and they sum to 1
/// (paper, before eq. (coupled dynamics 2)).
void validateLoadShares(const std::vector<CoupledAgentModel>& agents);

/// Value and exact Jacobians of f~_i: A = d f~/d x (2n x 2n), Bu = d f~/d u (2n x m), by
/// forward-mode AD on the same code. `ad` is a preallocated workspace.
void coupledDynamicsDerivatives(const CoupledAgentModel& model, CoupledAgentDataTpl<AD>& ad,
                                const VecX<double>& x, const VecT<double>& u, VecX<double>& f,
                                MatD& A, MatD& Bu);

/// Object pose x_Oi and velocity v_Oi from agent i's state, with their Jacobians w.r.t. x_i
/// (the quantities a follower's grasp-consistency equalities constrain).
void objectStateDerivatives(const CoupledAgentModel& model, CoupledAgentDataTpl<AD>& ad,
                            const VecX<double>& x, VecT<double>& x_O, VecT<double>& v_O, MatD& dx_O,
                            MatD& dv_O);

}  // namespace cotrans
