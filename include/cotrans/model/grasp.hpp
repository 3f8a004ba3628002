// Rigid grasp: the object's pose and velocity seen through one agent's kinematics.
// Paper, Section 3.1.3 "Coupled Dynamics":
//   p_O = p_E + R_E p^E_{O/E},  R_O = R_E R^E_O            eq. (coupled kinematics)
//   v_O = J_iO(q_i) v_i,  J_iO = [I  S(p_{E/O}); 0  I]      eqs. (object-end-effector jacobian),
//                                                            (jacobian O_i)
//   J_Oi = J_iO^-1,  G = [J_O1; ...; J_ON],  lambda_O = G^T lambda   eq. (grasp matrix)
// The paper writes eta_O = eta_E + eta_{O/E}; that sum holds only for rotations about one axis
// (as in its planar example); here orientations compose as rotation matrices, which agrees with
// the paper wherever its formula is valid.
#pragma once

#include <vector>

#include "cotrans/model/object.hpp"
#include "cotrans/model/robot_algorithms.hpp"

namespace cotrans {

/// Where the object's frame O sits in the end-effector frame E (constant: the grasp is rigid).
struct Grasp {
  Eigen::Vector3d p_EO = Eigen::Vector3d::Zero();      ///< p^E_{O/E}
  Eigen::Matrix3d R_EO = Eigen::Matrix3d::Identity();  ///< R^E_O
};

/// Object pose, velocity and grasp Jacobians from agent i's state (uses p_E, R_E and J of `d`:
/// call after forwardKinematics and computeJacobian).
template <class S>
struct GraspKinematicsTpl {
  Vec3<S> p_O;
  Mat3<S> R_O;
  VecT<S> x_O;        ///< x_Oi(q_i), task coordinates
  MatTT<S> J_iO;      ///< v_O = J_iO v_i (task block)
  MatTT<S> J_Oi;      ///< J_iO^-1
  VecT<S> v_i;        ///< J_i qdot
  VecT<S> v_O;        ///< v_Oi(q_i, qdot_i)
  VecT<S> Jdot_iO_v;  ///< d/dt(J_iO) v_i
};

template <class S>
Mat6<S> graspJacobian6(const Vec3<S>& p_EO_world) {
  // J_iO with p_{E/O} = -p_EO_world (position of E relative to O)
  Mat6<S> J = Mat6<S>::Identity();
  J.template topRightCorner<3, 3>() = skew<S>(Vec3<S>(-p_EO_world));
  return J;
}

/// Object pose and grasp Jacobians of one agent.
template <class S, class VecQd>
void computeGraspKinematics(const RobotModel& robot, const ObjectModel& obj, const Grasp& grasp,
                            const RobotDataTpl<S>& d, const VecQd& qd, GraspKinematicsTpl<S>& k) {
  const Vec3<S> r_EO = d.R_E * grasp.p_EO.template cast<S>();  // p_O - p_E in world
  k.p_O = d.p_E + r_EO;
  k.R_O = d.R_E * grasp.R_EO.template cast<S>();
  k.x_O = objectCoordinates<S>(obj, k.p_O, k.R_O);
  const Mat6<S> J6 = graspJacobian6<S>(r_EO);
  k.J_iO = selectBlock<S>(robot.task, J6);
  Mat6<S> J6inv = Mat6<S>::Identity();
  J6inv.template topRightCorner<3, 3>() = skew<S>(r_EO);
  k.J_Oi = selectBlock<S>(robot.task, J6inv);
  k.v_i = d.J * qd.template cast<S>();
  k.v_O = k.J_iO * k.v_i;
  // d/dt J_iO = [0 S(d/dt p_{E/O}); 0 0], d/dt p_{E/O} = omega x p_{E/O}
  const Vec6<S> v6 = expandRows<S>(robot.task, k.v_i);
  const Vec3<S> w = v6.template tail<3>();
  const Vec3<S> rdot = w.cross(Vec3<S>(-r_EO));
  Vec6<S> jd = Vec6<S>::Zero();
  jd.template head<3>() = rdot.cross(w);
  k.Jdot_iO_v = selectRows<S>(robot.task, jd);
}

/// Grasp matrix G(q) = [J_O1; ...; J_ON] (6N x 6 in the paper; mN x m here), eq. (grasp matrix).
Eigen::MatrixXd graspMatrix(const std::vector<MatTT<double>>& J_Oi);

/// Twist-space pose error [p_b - p_a; log(R_b R_a^T)] restricted to the task rows.
VecT<double> poseError(const std::vector<TaskComponent>& task, const Eigen::Vector3d& p_a,
                       const Eigen::Matrix3d& R_a, const Eigen::Vector3d& p_b,
                       const Eigen::Matrix3d& R_b);

struct IkSettings {
  int max_iterations = 100;
  double tolerance = 1e-12;  ///< on the norm of the pose error
};
struct IkResult {
  VecJ<double> q;
  bool converged = false;
  bool within_limits = false;
  double residual = 0.0;
  int iterations = 0;
};

/// Inverse kinematics of one agent: q_i with x_Oi(q_i) = (p_O, R_O), by Gauss-Newton with
/// minimum-norm steps from `seed` and a backtracking line search on the pose error. For the
/// paper's example robot the solution inside the joint limits is unique.
IkResult inverseKinematics(const RobotModel& robot, const ObjectModel& obj, const Grasp& grasp,
                           const Eigen::Vector3d& p_O, const Eigen::Matrix3d& R_O,
                           const VecJ<double>& seed, RobotData& d, const IkSettings& settings = {});

/// The middle of every finite joint range (0 where the range is unbounded): a seed for IK.
VecJ<double> jointRangeMidpoint(const RobotModel& robot);

/// Full pose (p_O, R_O) of task coordinates x_O; coordinates outside the task space are taken
/// from the reference pose.
void poseFromObjectCoordinates(const ObjectModel& obj, const VecT<double>& x_O,
                               const Eigen::Vector3d& p_ref, const Eigen::Matrix3d& R_ref,
                               Eigen::Vector3d& p_O, Eigen::Matrix3d& R_O);

}  // namespace cotrans
