// Ground-truth closed-chain dynamics of the whole team plus the object (the plant's model).
// Controllers never call this; the simulator integrates it.
//
// Unknowns qdd_i, vdot_O and the grasp wrenches lambda_i (task space) satisfy
//   B_i qdd_i + h_i = tau_i - J_i^T lambda_i          eq. (manipulator joint space dynamics)
//   M_O vdot_O + C_O v_O + g_O = sum_i J_Oi^T lambda_i  eqs. (object dynamics_2), (grasp matrix)
//   J_i qdd_i + Jdot_i qd_i = J_Oi vdot_O + Jdot_Oi v_O (the rigid grasp, differentiated twice)
// Eliminating lambda_i with M_i = (J_i B_i^-1 J_i^T)^-1 gives one m x m SPD system for vdot_O:
//   (M_O + sum J_Oi^T M_i J_Oi) vdot_O = sum J_Oi^T M_i a_i - C_O v_O - g_O,
//   a_i = J_i B_i^-1 (tau_i - h_i) + Jdot_i qd_i - Jdot_Oi v_O,
//   lambda_i = M_i (a_i - J_Oi vdot_O),  qdd_i = B_i^-1 (tau_i - h_i - J_i^T lambda_i).
// The object's pose and velocity are read through agent 1's kinematics; after each step the
// other agents are projected back onto the grasp constraints (post-stabilization), which removes
// integration drift; the projection is not energy-preserving by construction, so the tests bound
// the total energy drift of whole runs.
#pragma once

#include <vector>

#include <Eigen/Core>

#include "cotrans/model/coupled.hpp"
#include "cotrans/model/team_dynamics.hpp"

namespace cotrans {

/// Workspace of the plant: the dynamics terms plus the integrator stages.
struct TeamData : TeamDynamicsDataTpl<double> {
  explicit TeamData(const TeamModel& model);
  Eigen::VectorXd k1, k2, k3, k4, tmp;  ///< integrator stages
};

/// xdot of the stacked state x = [q_1; qd_1; ...; q_N; qd_N] under joint torques tau = [tau_i].
void teamForwardDynamics(const TeamModel& model, TeamData& d, const Eigen::VectorXd& x,
                         const Eigen::VectorXd& tau, Eigen::VectorXd& xdot);
/// xdot under an input read as `kind` (joint torques, or task wrenches u_i with
/// tau_i = J_i(q_i)^T u_i at this state), minus the viscous torque joint_damping * qd_i.
/// Throws std::runtime_error when the accelerations are not finite (a kinematic singularity).
/// `passive` (optional): the robots that apply their passive torque instead (teamAccelerations).
void teamForwardDynamics(const TeamModel& model, TeamData& d, const Eigen::VectorXd& x,
                         const Eigen::VectorXd& input, TeamInput kind, double joint_damping,
                         Eigen::VectorXd& xdot, const std::vector<char>* passive = nullptr);

/// The passive load (PassiveLoad, coupled.hpp) of the robots `passive` (0-based) at the team
/// state x: M_L = sum_p J_Op^T M_p J_Op and b_L = -sum_p J_Op^T M_p a_p with the passive torque
/// and without joint damping, each robot's terms at its own kinematics and J_Op about the object
/// pose through agent `reference`'s (the frame the agents' models use). The same terms as the
/// plant's (teamAccelerations), so that the live agents' models with this load reproduce the
/// plant's object acceleration at x. Empty when `passive` is empty.
PassiveLoad passiveLoad(const TeamModel& model, TeamData& d, const Eigen::VectorXd& x,
                        const std::vector<int>& passive);

/// Kinetic plus potential energy of agents and object.
double teamEnergy(const TeamModel& model, TeamData& d, const Eigen::VectorXd& x);

/// Largest grasp inconsistency: max over agents of the norm of the twist-space pose error and
/// of the velocity error between the object as seen by agent i and by agent 1.
struct GraspViolation {
  double pose = 0.0;
  double velocity = 0.0;
};
GraspViolation teamGraspViolation(const TeamModel& model, TeamData& d, const Eigen::VectorXd& x);

/// Moves agents 2..N onto the object pose and velocity of agent 1 (Gauss-Newton in the
/// B_i-weighted minimum-norm sense); agent 1 is the reference.
void teamProject(const TeamModel& model, TeamData& d, Eigen::VectorXd& x);

/// Sets every agent's qd_i to the minimum-norm (B_i-weighted) solution of J_iO J_i qd_i = v_O.
void teamSetObjectVelocity(const TeamModel& model, TeamData& d, Eigen::VectorXd& x,
                           const VecT<double>& v_O);

/// Stacked state from per-agent joint positions (velocities zero).
Eigen::VectorXd teamState(const TeamModel& model, const std::vector<VecJ<double>>& q);

/// One classical Runge-Kutta 4 step of length dt with zero-order-hold torques, then projection.
void teamStepRK4(const TeamModel& model, TeamData& d, Eigen::VectorXd& x,
                 const Eigen::VectorXd& tau, double dt);
/// One classical RK4 step of the continuous-time plant under an input held over the step and
/// read as `kind`: with task wrenches, tau_i = J_i(q_i)^T u_i - joint_damping qd_i is evaluated
/// at each of the four stages (so the step length changes only the truncation error, O(dt^4)
/// per unit time, not the physics), then projection.
void teamStepRK4(const TeamModel& model, TeamData& d, Eigen::VectorXd& x,
                 const Eigen::VectorXd& input, TeamInput kind, double joint_damping, double dt,
                 const std::vector<char>* passive = nullptr);

}  // namespace cotrans
