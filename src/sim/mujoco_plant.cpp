#include "cotrans/sim/mujoco_plant.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include <mujoco/mujoco.h>
#include <Eigen/Geometry>

#include "cotrans/model/grasp.hpp"
#include "cotrans/model/robot_algorithms.hpp"
#include "cotrans/sim/closed_loop.hpp"

namespace cotrans {

namespace {

int idOf(const mjModel* m, mjtObj type, const std::string& name) {
  const int id = mj_name2id(m, type, name.c_str());
  if (id < 0) throw std::runtime_error("MuJoCo team model: no element named '" + name + "'");
  return id;
}

Eigen::Matrix3d rotationOf(const mjtNum* xmat) {
  return Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(xmat);
}

}  // namespace

MujocoPlant::MujocoPlant(const TeamModel& team, const std::vector<Ellipsoid>& obstacles,
                         const TeamMjcfOptions& options)
    : team_(team),
      xml_(teamToMjcf(team, obstacles, options)),
      mj_(xml_),
      x_(Eigen::VectorXd::Zero(team.nx())) {
  const mjModel* m = mj_.model();
  const int N = team_.agents();
  for (int i = 0; i < N; ++i) {
    const RobotModel& r = team_.robots[static_cast<std::size_t>(i)];
    const std::string pre = teamAgentPrefix(i);
    std::vector<int> qa, da, aa;
    for (const Joint& j : r.joints) {
      const int jid = idOf(m, mjOBJ_JOINT, pre + j.name);
      qa.push_back(m->jnt_qposadr[jid]);
      da.push_back(m->jnt_dofadr[jid]);
      aa.push_back(idOf(m, mjOBJ_ACTUATOR, pre + j.name + "_motor"));
    }
    qpos_adr_.push_back(qa);
    dof_adr_.push_back(da);
    rdata_.emplace_back(r);
    act_id_.push_back(aa);
    site_.push_back(idOf(m, mjOBJ_SITE, pre + "ee"));
    buoyancy_.emplace_back(m, r, pre);
    body_.push_back(idOf(m, mjOBJ_BODY, pre + r.links.back().name));
    const Pose ee = endEffectorInLastBody(r);
    const Grasp& g = team_.grasps[static_cast<std::size_t>(i)];
    Pose rel;
    rel.p = ee.p + ee.R * g.p_EO;
    rel.R = ee.R * g.R_EO;
    rel_.push_back(rel);
  }
  obj_body_ = idOf(m, mjOBJ_BODY, kMjcfObjectName);
  const int oj = idOf(m, mjOBJ_JOINT, kMjcfObjectName);
  obj_qpos_ = m->jnt_qposadr[oj];
  obj_dof_ = m->jnt_dofadr[oj];
  jacp_.resize(3 * m->nv);
  jacr_.resize(3 * m->nv);
}

double MujocoPlant::timestep() const {
  return mj_.model()->opt.timestep;
}

void MujocoPlant::reset(const Eigen::VectorXd& x0) {
  if (x0.size() != x_.size())
    throw std::invalid_argument("MujocoPlant::reset: state of size " + std::to_string(x0.size()) +
                                ", expected " + std::to_string(x_.size()));
  mjModel* m = mj_.model();
  mjData* d = mj_.data();
  mj_resetData(m, d);
  for (int i = 0; i < team_.agents(); ++i) {
    const auto ui = static_cast<std::size_t>(i);
    const int n = team_.robots[ui].nq();
    const int off = team_.stateOffset(i);
    for (int k = 0; k < n; ++k) {
      d->qpos[qpos_adr_[ui][static_cast<std::size_t>(k)]] = x0(off + k);
      d->qvel[dof_adr_[ui][static_cast<std::size_t>(k)]] = x0(off + n + k);
    }
  }
  // the object where agent 1's grasp holds it, moving with agent 1's end-effector
  const RobotModel& r = team_.robots[0];
  const int n = r.nq();
  RobotData rd(r);
  const VecJ<double> q = x0.segment(0, n), qd = x0.segment(n, n);
  forwardKinematics(r, rd, q);
  computeJacobian(r, rd);
  const Grasp& g = team_.grasps[0];
  const Eigen::Vector3d p_O = rd.p_E + rd.R_E * g.p_EO;
  const Eigen::Matrix3d R_O = rd.R_E * g.R_EO;
  const Vec6<double> tw = rd.J6 * qd;  // [v_E; omega]
  const Eigen::Vector3d omega = tw.tail<3>();
  const Eigen::Vector3d v_O = tw.head<3>() + omega.cross(p_O - rd.p_E);
  const Eigen::Quaterniond quat(R_O);
  for (int k = 0; k < 3; ++k) d->qpos[obj_qpos_ + k] = p_O(k);
  d->qpos[obj_qpos_ + 3] = quat.w();
  d->qpos[obj_qpos_ + 4] = quat.x();
  d->qpos[obj_qpos_ + 5] = quat.y();
  d->qpos[obj_qpos_ + 6] = quat.z();
  const Eigen::Vector3d omega_local = R_O.transpose() * omega;
  for (int k = 0; k < 3; ++k) {
    d->qvel[obj_dof_ + k] = v_O(k);
    d->qvel[obj_dof_ + 3 + k] = omega_local(k);
  }
  mj_forward(m, d);
  readState();
}

void MujocoPlant::step(const std::vector<VecT<double>>& u, double dt) {
  mjModel* m = mj_.model();
  mjData* d = mj_.data();
  const int N = team_.agents();
  if (static_cast<int>(u.size()) != N)
    throw std::invalid_argument("MujocoPlant::step: " + std::to_string(u.size()) + " inputs for " +
                                std::to_string(N) + " agents");
  const double h = m->opt.timestep;
  const double ratio = dt / h;
  const long substeps = std::lround(ratio);
  if (!(substeps >= 1) || std::abs(ratio - static_cast<double>(substeps)) > 1e-9 * ratio)
    throw std::invalid_argument("MujocoPlant::step: dt " + std::to_string(dt) +
                                " is not a whole multiple of MuJoCo's timestep " +
                                std::to_string(h));
  for (long s = 0; s < substeps; ++s) {
    mj_step1(m, d);  // positions and velocities of this state: kinematics, Jacobians
    // the fluid's buoyancy on every buoyant link (MujocoBuoyancy), at this substep's poses
    mju_zero(d->qfrc_applied, m->nv);
    for (const MujocoBuoyancy& b : buoyancy_) b.addTo(m, d, d->qfrc_applied);
    for (int i = 0; i < N; ++i) {
      const auto ui = static_cast<std::size_t>(i);
      const RobotModel& r = team_.robots[ui];
      mj_jacSite(m, d, jacp_.data(), jacr_.data(), site_[ui]);
      using RowMajor3 = Eigen::Matrix<double, 3, Eigen::Dynamic, Eigen::RowMajor>;
      const Eigen::Map<const RowMajor3> Jp(jacp_.data(), 3, m->nv), Jr(jacr_.data(), 3, m->nv);
      // an over-actuated robot adds its null-space controller tau_bar_i (nullSpaceTorque),
      // computed by the robot from its own model at the measured joint state
      VecJ<double> tau_bar = VecJ<double>::Zero(r.nq());
      if (ui < passive_.size() && passive_[ui] != 0) {
        // a passive robot (a dead agent's, after a failover): its drives compensate its own
        // gravity (passiveTorque), computed by the robot from its own model
        VecJ<double> q(r.nq()), qd(r.nq());
        for (int k = 0; k < r.nq(); ++k) {
          q(k) = d->qpos[qpos_adr_[ui][static_cast<std::size_t>(k)]];
          qd(k) = d->qvel[dof_adr_[ui][static_cast<std::size_t>(k)]];
        }
        computeAgentTerms(r, rdata_[ui], q, qd);
        const VecJ<double> tau_p = passiveTorque(r, rdata_[ui], q, qd);
        for (int k = 0; k < r.nq(); ++k)
          d->ctrl[act_id_[ui][static_cast<std::size_t>(k)]] = tau_p(k);
        continue;
      }
      if (r.nq() > r.m()) {
        VecJ<double> q(r.nq()), qd(r.nq());
        for (int k = 0; k < r.nq(); ++k) {
          q(k) = d->qpos[qpos_adr_[ui][static_cast<std::size_t>(k)]];
          qd(k) = d->qvel[dof_adr_[ui][static_cast<std::size_t>(k)]];
        }
        computeAgentTerms(r, rdata_[ui], q, qd);
        tau_bar = nullSpaceTorque(r, rdata_[ui], q, qd);
      }
      for (int k = 0; k < r.nq(); ++k) {
        const int dof = dof_adr_[ui][static_cast<std::size_t>(k)];
        double tau = tau_bar(k);
        for (int row = 0; row < r.m(); ++row) {
          const int t = r.taskRow(row);
          tau += (t < 3 ? Jp(t, dof) : Jr(t - 3, dof)) * u[ui](row);
        }
        d->ctrl[act_id_[ui][static_cast<std::size_t>(k)]] = tau;
      }
    }
    mj_step2(m, d);
    if (d->warning[mjWARN_BADQACC].number > 0)
      throw std::runtime_error(
          "MuJoCo: unstable simulation (bad qacc) at t = " + std::to_string(d->time) + " s");
  }
  mj_kinematics(m, d);  // body poses at the new state, for the weld violation
  readState();
}

void MujocoPlant::setPassive(int agent, bool passive) {
  if (agent < 0 || agent >= team_.agents())
    throw std::invalid_argument("MujocoPlant::setPassive: agent " + std::to_string(agent + 1) +
                                " not in the team");
  passive_.resize(static_cast<std::size_t>(team_.agents()), 0);
  passive_[static_cast<std::size_t>(agent)] = passive ? 1 : 0;
}

void MujocoPlant::readState() {
  const mjData* d = mj_.data();
  for (int i = 0; i < team_.agents(); ++i) {
    const auto ui = static_cast<std::size_t>(i);
    const int n = team_.robots[ui].nq();
    const int off = team_.stateOffset(i);
    for (int k = 0; k < n; ++k) {
      x_(off + k) = d->qpos[qpos_adr_[ui][static_cast<std::size_t>(k)]];
      x_(off + n + k) = d->qvel[dof_adr_[ui][static_cast<std::size_t>(k)]];
    }
  }
  if (!x_.allFinite())
    throw std::runtime_error("MuJoCo: the state is not finite at t = " + std::to_string(d->time) +
                             " s");
  const Eigen::Map<const Eigen::Vector3d> p_O(d->xpos + 3 * obj_body_);
  const Eigen::Matrix3d R_O = rotationOf(d->xmat + 9 * obj_body_);
  weld_ = WeldViolation{};
  for (std::size_t i = 0; i < body_.size(); ++i) {
    const Eigen::Map<const Eigen::Vector3d> p_B(d->xpos + 3 * body_[i]);
    const Eigen::Matrix3d R_B = rotationOf(d->xmat + 9 * body_[i]);
    const Eigen::Vector3d p_want = p_B + R_B * rel_[i].p;
    const Eigen::Matrix3d R_want = R_B * rel_[i].R;
    weld_.position_m = std::max(weld_.position_m, (p_O - p_want).norm());
    weld_.angle_rad =
        std::max(weld_.angle_rad, Eigen::AngleAxisd(R_want.transpose() * R_O).angle());
  }
}

TeamMjcfOptions mujocoOptions(const Scenario& sc) {
  const PlantSpec& p = sc.spec().plant;
  TeamMjcfOptions o;
  // the longest step of at most plant.mujoco_timestep that divides plant_dt
  const double k = std::ceil(sc.plant_dt() / p.mujoco_timestep * (1.0 - 1e-12));
  o.timestep = sc.plant_dt() / std::max(1.0, k);
  o.weld_solref = p.weld_solref;
  o.weld_solimp = p.weld_solimp;
  o.joint_damping = p.joint_damping;
  o.joint_frictionloss = p.joint_friction;
  return o;
}

std::unique_ptr<Plant> makeScenarioPlant(const Scenario& sc) {
  if (sc.spec().plant.type == "mujoco")
    return std::make_unique<MujocoPlant>(mismatchedTeam(sc.team(), sc.spec().plant.mismatch),
                                         sc.obstacles(), mujocoOptions(sc));
  return makeRk4Plant(sc);
}

}  // namespace cotrans
