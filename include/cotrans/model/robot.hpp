// Description of one agent (mobile base + arm) as a serial kinematic chain given by data.
//
// Paper, Section 3.1.1 "Robotic Agents": q_i = [p_B, eta_B, alpha] for the general agent; the
// base's position and x-y-z Euler angles are the first joints of the chain (three prismatic joints
// along world x, y, z, then three revolute joints about x, y', z''), so the chain's geometric
// Jacobian is exactly the paper's J_i of eq. (diff_kinematics) with the representation Jacobian
// J_B in its base-orientation columns.
#pragma once

#include <limits>
#include <string>
#include <vector>

#include <Eigen/Core>

namespace cotrans {

/// A rigid transform: position p and rotation R of a child frame in its parent frame.
struct Pose {
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
};

/// a * b: the frame b (given in frame a) in a's parent frame.
inline Pose compose(const Pose& a, const Pose& b) {
  Pose c;
  c.p = a.p + a.R * b.p;
  c.R = a.R * b.R;
  return c;
}

/// An ellipsoid {x : (x - c)^T (R diag(semi_axes)^-2 R^T) (x - c) <= 1}, in some body frame.
struct Ellipsoid {
  Eigen::Vector3d center = Eigen::Vector3d::Zero();
  Eigen::Vector3d semi_axes = Eigen::Vector3d::Ones();
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  /// Shape matrix Sigma = R diag(semi_axes^2) R^T (the inverse of the paper's P).
  Eigen::Matrix3d shape() const;
};

/// Rigid body parameters of one link, expressed in the link frame.
struct Link {
  std::string name;
  double mass = 0.0;
  Eigen::Vector3d com = Eigen::Vector3d::Zero();      ///< centre of mass in link frame
  Eigen::Matrix3d inertia = Eigen::Matrix3d::Zero();  ///< about the COM, link-frame axes
  std::vector<Ellipsoid> volumes;                     ///< bounding ellipsoids (the set A_i)
  /// Buoyancy (docs/model.md, "Buoyancy"): the fluid volume V the link displaces (m^3, 0: none)
  /// and its centre of buoyancy (the centroid of that volume, link frame). In a fluid of density
  /// rho (RobotModel::fluid_density) the link feels the force -rho V gravity at this point.
  double buoyancy_volume = 0.0;
  Eigen::Vector3d buoyancy_center = Eigen::Vector3d::Zero();
};

enum class JointType { kPrismatic, kRevolute };

/// One 1-DOF joint. Link k frame = link k-1 frame * origin * motion(axis, q_k).
struct Joint {
  std::string name;
  JointType type = JointType::kRevolute;
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();  ///< unit axis in the joint frame
  Pose origin;                                      ///< joint frame in the parent link frame
  double lower = -std::numeric_limits<double>::infinity();  ///< position limit
  double upper = std::numeric_limits<double>::infinity();
  double velocity_limit = std::numeric_limits<double>::infinity();  ///< |qdot_k| bound
  /// Problem 1's joint input bounds (Section 4, the set U_i): |tau_k| <= effort_limit and
  /// |tau_dot_k| <= effort_rate_limit, tau = J^T u + tau_bar (eq. tau and u). N or N m (a base
  /// joint's is the force or moment on the base); infinite: no bound.
  double effort_limit = std::numeric_limits<double>::infinity();
  double effort_rate_limit = std::numeric_limits<double>::infinity();
};

/// A joint of the given fields (vmax: its velocity_limit).
Joint makeJoint(const std::string& name, JointType type, const Eigen::Vector3d& axis,
                const Pose& origin, double lower, double upper, double vmax);

/// Components of the end-effector spatial velocity [v; omega] (world frame).
enum class TaskComponent { kVx = 0, kVy, kVz, kWx, kWy, kWz };

/// One agent: a fixed world root, a serial chain of joints each moving one link, and an
/// end-effector frame on the last link. Immutable once built; evaluations write RobotData.
struct RobotModel {
  std::string name;
  std::vector<Joint> joints;  ///< joints[k] moves links[k]
  std::vector<Link> links;
  Pose ee;  ///< end-effector frame E in the last link's frame
  /// Selected rows of [v; omega]: the task space in which the agent can move (all six for the
  /// general agent; x, y, z, omega_x for the paper's planar example). The rows left out must be
  /// identically zero in the chain's Jacobian (checked by validate()).
  std::vector<TaskComponent> task;
  Eigen::Vector3d gravity = Eigen::Vector3d(0, 0, -9.81);
  /// Density rho of the fluid the robot moves in (kg/m^3; 0: none, as in air, where buoyancy is
  /// negligible). With the links' buoyancy volumes it gives each link the buoyant mass rho V, a
  /// negative mass at the centre of buoyancy in the gravity terms g_q and g_i (docs/model.md).
  double fluid_density = 0.0;
  /// rho V of link k: the mass of the fluid it displaces (kg).
  double buoyantMass(int k) const {
    return fluid_density * links[static_cast<std::size_t>(k)].buoyancy_volume;
  }
  /// Joints whose speeds share the norm bound ||alpha_dot|| <= arm_speed_limit (the arm).
  std::vector<int> arm_joints;
  double arm_speed_limit = std::numeric_limits<double>::infinity();
  /// Over-actuated robots (n_i > m): the robot's null-space controller, the paper's tau_bar_i
  /// of eq. (tau and u):
  ///   tau_bar = (I - J^T Jbar^T)(h - B a_N),  a_N = K_N qd + K_P (q - q_ref) on the arm joints,
  /// with Jbar = B^-1 J^T M_i the dynamically consistent inverse. It leaves every end-effector
  /// force and acceleration unchanged, cancels gravity and Coriolis forces in the null space of
  /// J, damps the null-space motion (K_N, 1/s) and pulls the arm joints towards the posture
  /// q_ref (K_P, 1/s^2; the scenario's start configuration), which keeps them off their limits
  /// while the base takes the motion (model/coupled.hpp, model/team_dynamics.hpp). Unused when
  /// n_i = m.
  double nullspace_damping = 2.0;
  double nullspace_stiffness = 1.0;
  /// q_ref of the null-space posture (dim nq, read on arm_joints only); empty: no posture term.
  Eigen::VectorXd nullspace_posture;
  /// The drives' dynamic braking when the robot is passive (its agent dead: passiveTorque,
  /// model/team_dynamics.hpp; docs/controllers.md, "Leader failover"): a viscous torque
  /// -passive_damping qd on every joint (N m s/rad, N s/m), as a servo drive that lost its
  /// controller gives with its motor phases shorted. 0: none.
  double passive_damping = 5.0;

  int nq() const { return static_cast<int>(joints.size()); }
  int m() const { return static_cast<int>(task.size()); }
  /// Index in the 6-D spatial velocity of task row r.
  int taskRow(int r) const { return static_cast<int>(task[static_cast<std::size_t>(r)]); }

  /// Throws std::invalid_argument naming the offending field when the description is
  /// inconsistent (sizes, non-unit axes, non-orthonormal rotations, negative mass, inertia not
  /// positive semi-definite, task rows the chain can move in but that are left out, ...).
  void validate() const;
};

/// The paper's example robot (Section 5; geometry from shared/spec/paper-scenario.md):
/// q = [x_B, y_B, a1, a2], base at height h, planar 2R arm in the world y-z plane with both
/// axes along world x; task space x, y, z, omega_x.
struct PlanarMobileManipulatorParams {
  double h = 0.2;   ///< height of the first arm joint above the ground plane
  double l1 = 1.0;  ///< link lengths
  double l2 = 1.0;
  double base_mass = 2.0;  ///< chosen (the paper gives none): see docs/model.md
  double link_mass = 0.2;
  double link_radius = 0.05;
  Eigen::Vector3d base_size = Eigen::Vector3d(0.4, 0.6, 0.2);    ///< box, for the base inertia
  Eigen::Vector3d base_volume = Eigen::Vector3d(0.2, 0.3, 0.1);  ///< base ellipsoid semi-axes
  double link_volume_radius = 0.1;  ///< link ellipsoids: x/y semi-axes; z semi-axis l/2 + this
  double a1_lower = -3.1, a1_upper = 3.1, a2_lower = -3.1, a2_upper = 3.1;
  double base_speed_limit = std::numeric_limits<double>::infinity();
  double arm_speed_limit = 1.0;  ///< ||alpha_dot|| <= 1 (paper, Section 3)
};
RobotModel makePlanarMobileManipulator(const std::string& name,
                                       const PlanarMobileManipulatorParams& p);

/// General mobile manipulator: 6-DOF floating base q = [p_B, eta_B] (x-y-z Euler angles, the
/// paper's q_i = [p_B, eta_B, alpha]) carrying an arm of revolute joints given as data.
struct ArmJointSpec {
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();
  Pose origin;          ///< in the previous link's frame (the base for the first joint)
  double length = 0.3;  ///< link length along its z axis (for mass distribution and volume)
  double mass = 0.5;
  double buoyancy_volume = 0.0;  ///< displaced volume (m^3), centred at the middle of the link
  double lower = -3.1, upper = 3.1;
};
struct FloatingBaseManipulatorParams {
  double base_mass = 4.0;
  Eigen::Matrix3d base_inertia = Eigen::Vector3d(0.08, 0.08, 0.12).asDiagonal();
  Eigen::Vector3d base_volume = Eigen::Vector3d(0.35, 0.35, 0.15);
  /// The base's displaced volume (m^3) and centre of buoyancy (base frame, whose origin is the
  /// base's centre of mass): above the centre of mass, the buoyancy rights the vehicle.
  double base_buoyancy_volume = 0.0;
  Eigen::Vector3d base_buoyancy_center = Eigen::Vector3d::Zero();
  std::vector<ArmJointSpec> arm;
  double link_radius = 0.04;
  double theta_limit = 1.4;  ///< |theta_B| bound (below pi/2: representation singularity)
  double arm_speed_limit = 1.0;
  double nullspace_damping = 2.0;    ///< RobotModel::nullspace_damping (n > 6 with a 6-D task)
  double nullspace_stiffness = 1.0;  ///< RobotModel::nullspace_stiffness
};
RobotModel makeFloatingBaseManipulator(const std::string& name,
                                       const FloatingBaseManipulatorParams& p);
/// A 3-joint arm (yaw, pitch, pitch) hanging below the base: a ready-made aerial manipulator.
FloatingBaseManipulatorParams defaultAerialManipulatorParams();

}  // namespace cotrans
