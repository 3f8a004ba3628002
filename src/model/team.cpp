#include "cotrans/model/team.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include <Eigen/Cholesky>

namespace cotrans {

int TeamModel::stateOffset(int i) const {
  int off = 0;
  for (int k = 0; k < i; ++k) off += 2 * robots[static_cast<std::size_t>(k)].nq();
  return off;
}
int TeamModel::nx() const {
  return stateOffset(agents());
}
int TeamModel::inputOffset(int i) const {
  return stateOffset(i) / 2;
}
int TeamModel::nu() const {
  return nx() / 2;
}

void TeamModel::validate() const {
  if (robots.empty()) throw std::invalid_argument("team: at least one agent expected");
  if (grasps.size() != robots.size())
    throw std::invalid_argument("team: one grasp per agent expected");
  object.validate();
  for (const RobotModel& r : robots) {
    r.validate();
    if (r.task != object.task)
      throw std::invalid_argument("team: agent '" + r.name +
                                  "' task space differs from the object's");
  }
}

TeamData::TeamData(const TeamModel& model) : TeamDynamicsDataTpl<double>(model) {
  const auto nx = static_cast<Eigen::Index>(model.nx());
  k1.setZero(nx);
  k2.setZero(nx);
  k3.setZero(nx);
  k4.setZero(nx);
  tmp.setZero(nx);
}

namespace {

// kinematics and dynamics terms of every agent, and the object through agent 1
void computeAll(const TeamModel& model, TeamData& d, const Eigen::VectorXd& x) {
  for (int i = 0; i < model.agents(); ++i) {
    const RobotModel& r = model.robots[static_cast<std::size_t>(i)];
    const int n = r.nq();
    const int off = model.stateOffset(i);
    RobotData& rd = d.robot[static_cast<std::size_t>(i)];
    computeAgentTerms(r, rd, x.segment(off, n), x.segment(off + n, n));
    computeGraspKinematics(r, model.object, model.grasps[static_cast<std::size_t>(i)], rd,
                           x.segment(off + n, n), d.grasp[static_cast<std::size_t>(i)]);
  }
  d.p_O = d.grasp[0].p_O;
  d.R_O = d.grasp[0].R_O;
  d.v_O = d.grasp[0].v_O;
}

}  // namespace

void teamForwardDynamics(const TeamModel& model, TeamData& d, const Eigen::VectorXd& x,
                         const Eigen::VectorXd& tau, Eigen::VectorXd& xdot) {
  teamForwardDynamics(model, d, x, tau, TeamInput::kJointTorques, 0.0, xdot);
}

void teamForwardDynamics(const TeamModel& model, TeamData& d, const Eigen::VectorXd& x,
                         const Eigen::VectorXd& input, TeamInput kind, double joint_damping,
                         Eigen::VectorXd& xdot, const std::vector<char>* passive) {
  teamAccelerations(model, d, x, input, kind, xdot, joint_damping, passive);
  if (!xdot.allFinite()) {
    // J_i lost rank (a kinematic singularity): the task-space elimination is undefined there
    int worst = 0;
    double worst_det = std::numeric_limits<double>::infinity();
    for (int i = 0; i < model.agents(); ++i) {
      const RobotData& rd = d.robot[static_cast<std::size_t>(i)];
      const double det = std::abs((rd.J * rd.J.transpose()).determinant());
      if (det < worst_det) {
        worst_det = det;
        worst = i;
      }
    }
    throw std::runtime_error("plant: no finite accelerations; agent " + std::to_string(worst + 1) +
                             " has |det(J J^T)| = " + std::to_string(worst_det) +
                             " (kinematic singularity)");
  }
}

PassiveLoad passiveLoad(const TeamModel& model, TeamData& d, const Eigen::VectorXd& x,
                        const std::vector<int>& passive) {
  PassiveLoad load;
  if (passive.empty()) return load;
  const int m = model.m();
  computeAll(model, d, x);  // the object's pose and velocity through agent 1, as the plant's
  const std::vector<TaskComponent>& task = model.object.task;
  const Vec6<double> v6 = expandRows<double>(task, d.v_O);
  const Vec3<double> w = v6.tail<3>();
  load.M_L = MatTT<double>::Zero(m, m);
  load.b_L = VecT<double>::Zero(m);
  for (const int p : passive) {
    if (p < 0 || p >= model.agents())
      throw std::invalid_argument("passiveLoad: agent " + std::to_string(p + 1) + " not in 1.." +
                                  std::to_string(model.agents()));
    const auto up = static_cast<std::size_t>(p);
    const RobotModel& r = model.robots[up];
    const RobotData& rd = d.robot[up];
    const int n = r.nq();
    const int off = model.stateOffset(p);
    // J_Op about the object pose and d/dt(J_Op) v_O, as in teamAccelerations
    const Vec3<double> r_EO = d.p_O - rd.p_E;
    Mat6<double> J6 = Mat6<double>::Identity();
    J6.topRightCorner<3, 3>() = skew<double>(r_EO);
    const MatTT<double> J_Op = selectBlock<double>(task, J6);
    Vec6<double> jd = Vec6<double>::Zero();
    jd.head<3>() = w.cross(w.cross(Vec3<double>(-r_EO)));
    const VecJ<double> tau =
        passiveTorque(r, rd, VecJ<double>(x.segment(off, n)), VecJ<double>(x.segment(off + n, n)));
    const VecT<double> a = rd.Binv_JT.transpose() * VecJ<double>(tau - rd.h) + rd.Jdot_qdot -
                           selectRows<double>(task, jd);
    load.M_L += J_Op.transpose() * rd.M * J_Op;
    load.b_L -= J_Op.transpose() * (rd.M * a);
  }
  return load;
}

double teamEnergy(const TeamModel& model, TeamData& d, const Eigen::VectorXd& x) {
  computeAll(model, d, x);
  double e = 0.0;
  for (int i = 0; i < model.agents(); ++i) {
    const auto ui = static_cast<std::size_t>(i);
    const int n = model.robots[ui].nq();
    const int off = model.stateOffset(i);
    e += kineticEnergy(d.robot[ui], VecJ<double>(x.segment(off + n, n)));
    e += potentialEnergy(model.robots[ui], d.robot[ui]);
  }
  e += 0.5 * d.v_O.dot(objectInertia<double>(model.object, d.R_O) * d.v_O);
  e -= model.object.mass * model.object.gravity.dot(d.p_O);
  return e;
}

GraspViolation teamGraspViolation(const TeamModel& model, TeamData& d, const Eigen::VectorXd& x) {
  computeAll(model, d, x);
  GraspViolation v;
  for (int i = 1; i < model.agents(); ++i) {
    const auto& g = d.grasp[static_cast<std::size_t>(i)];
    v.pose = std::max(v.pose, poseError(model.object.task, g.p_O, g.R_O, d.p_O, d.R_O).norm());
    v.velocity = std::max(v.velocity, (g.v_O - d.v_O).norm());
  }
  return v;
}

void teamProject(const TeamModel& model, TeamData& d, Eigen::VectorXd& x) {
  const int off0 = model.stateOffset(0);
  const int n0 = model.robots[0].nq();
  RobotData& r0 = d.robot[0];
  forwardKinematics(model.robots[0], r0, x.segment(off0, n0));
  computeJacobian(model.robots[0], r0);
  GraspKinematicsTpl<double> g0;
  computeGraspKinematics(model.robots[0], model.object, model.grasps[0], r0,
                         x.segment(off0 + n0, n0), g0);
  for (int i = 1; i < model.agents(); ++i) {
    const auto ui = static_cast<std::size_t>(i);
    const RobotModel& r = model.robots[ui];
    RobotData& rd = d.robot[ui];
    const int n = r.nq();
    const int off = model.stateOffset(i);
    GraspKinematicsTpl<double>& g = d.grasp[ui];
    for (int it = 0; it < 4; ++it) {
      forwardKinematics(r, rd, x.segment(off, n));
      computeJacobian(r, rd);
      computeMassMatrix(r, rd);
      computeGraspKinematics(r, model.object, model.grasps[ui], rd, x.segment(off + n, n), g);
      const VecT<double> e = poseError(model.object.task, g.p_O, g.R_O, g0.p_O, g0.R_O);
      const MatTJ<double> Jt = g.J_iO * rd.J;
      const Eigen::LLT<MatJJ<double>> llt(rd.B);
      const MatJT<double> BinvJt = llt.solve(Jt.transpose());
      const MatTT<double> S = Jt * BinvJt;
      const VecT<double> ev = g0.v_O - g.v_O;
      const Eigen::LDLT<MatTT<double>> ldlt(S);
      x.segment(off + n, n) += BinvJt * ldlt.solve(ev);
      if (e.norm() < 1e-13) break;
      x.segment(off, n) += BinvJt * ldlt.solve(e);
    }
  }
}

void teamSetObjectVelocity(const TeamModel& model, TeamData& d, Eigen::VectorXd& x,
                           const VecT<double>& v_O) {
  for (int i = 0; i < model.agents(); ++i) {
    const auto ui = static_cast<std::size_t>(i);
    const RobotModel& r = model.robots[ui];
    RobotData& rd = d.robot[ui];
    const int n = r.nq();
    const int off = model.stateOffset(i);
    forwardKinematics(r, rd, x.segment(off, n));
    computeJacobian(r, rd);
    computeMassMatrix(r, rd);
    computeGraspKinematics(r, model.object, model.grasps[ui], rd, VecJ<double>::Zero(n),
                           d.grasp[ui]);
    const MatTJ<double> Jt = d.grasp[ui].J_iO * rd.J;
    const MatJT<double> BinvJt = rd.B.llt().solve(Jt.transpose());
    x.segment(off + n, n) = BinvJt * (Jt * BinvJt).ldlt().solve(v_O);
  }
}

Eigen::VectorXd teamState(const TeamModel& model, const std::vector<VecJ<double>>& q) {
  if (q.size() != model.robots.size()) throw std::invalid_argument("teamState: one q per agent");
  Eigen::VectorXd x = Eigen::VectorXd::Zero(model.nx());
  for (int i = 0; i < model.agents(); ++i) {
    const auto ui = static_cast<std::size_t>(i);
    if (q[ui].size() != model.robots[ui].nq()) throw std::invalid_argument("teamState: size of q");
    x.segment(model.stateOffset(i), model.robots[ui].nq()) = q[ui];
  }
  return x;
}

void teamStepRK4(const TeamModel& model, TeamData& d, Eigen::VectorXd& x,
                 const Eigen::VectorXd& tau, double dt) {
  teamStepRK4(model, d, x, tau, TeamInput::kJointTorques, 0.0, dt);
}

void teamStepRK4(const TeamModel& model, TeamData& d, Eigen::VectorXd& x,
                 const Eigen::VectorXd& input, TeamInput kind, double joint_damping, double dt,
                 const std::vector<char>* passive) {
  teamForwardDynamics(model, d, x, input, kind, joint_damping, d.k1, passive);
  d.tmp = x + 0.5 * dt * d.k1;
  teamForwardDynamics(model, d, d.tmp, input, kind, joint_damping, d.k2, passive);
  d.tmp = x + 0.5 * dt * d.k2;
  teamForwardDynamics(model, d, d.tmp, input, kind, joint_damping, d.k3, passive);
  d.tmp = x + dt * d.k3;
  teamForwardDynamics(model, d, d.tmp, input, kind, joint_damping, d.k4, passive);
  x += dt / 6.0 * (d.k1 + 2.0 * d.k2 + 2.0 * d.k3 + d.k4);
  teamProject(model, d, x);
}

}  // namespace cotrans
