#include "cotrans/agent/decentralized_agent.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <utility>

namespace cotrans {

namespace {

// appends volumes given in the world to `out` in the object frame (p_O, R_O)
void appendInObjectFrame(const std::vector<WorldEllipsoid<double>>& volumes,
                         const Eigen::Vector3d& p_O, const Eigen::Matrix3d& R_O,
                         std::vector<WorldEllipsoid<double>>& out) {
  for (const WorldEllipsoid<double>& v : volumes) {
    WorldEllipsoid<double> a;
    a.c = R_O.transpose() * (v.c - p_O);
    a.Sigma = R_O.transpose() * v.Sigma * R_O;
    out.push_back(a);
  }
}

// nodes 0..H of a transmitted trajectory read at instant j (shifted when it is older)
std::vector<VecT<double>> shiftedTrajectory(const std::vector<VecT<double>>& v, int made, int j) {
  std::vector<VecT<double>> s(v.size());
  for (std::size_t k = 0; k < v.size(); ++k)
    s[k] = v[shiftedNode(static_cast<int>(k), made, j, v.size())];
  return s;
}

}  // namespace

std::vector<WorldEllipsoid<double>> volumesAt(const RobotModel& r, RobotData& d,
                                              const VecJ<double>& q) {
  forwardKinematics(r, d, q);
  std::array<WorldEllipsoid<double>, kMaxVolumes> v;
  const int n = agentVolumes(r, d, v);
  return {v.begin(), v.begin() + n};
}

DecentralizedAgent::DecentralizedAgent(std::shared_ptr<const TeamTask> shared_task, int id,
                                       std::unique_ptr<NlpSolver> solver, WorkerPool& pool)
    : task_(std::move(shared_task)), pool_(&pool), id_(id) {
  if (!task_) throw std::invalid_argument("DecentralizedAgent: no task");
  const TeamTask& task = *task_;
  const TeamModel& team = task.team();
  if (id < 0 || id >= team.agents())
    throw std::invalid_argument("agent id " + std::to_string(id + 1) + ": 1.." +
                                std::to_string(team.agents()) + " expected");
  cfg_ = TeamConfiguration::initial(team.agents());
  conf_ = configureAgent(task, cfg_, id);
  ctrl_ = std::make_unique<AgentController>(id, task.agents()[static_cast<std::size_t>(id)],
                                            task.settingsOf(id), std::move(solver), pool);
  if (id == 0 && task.settingsOf(0).lqr_terminal_weight) {
    // the leader's equilibrium at the goal: at rest, holding its share against gravity
    const CoupledAgentModel& a = task.agents()[0];
    VecX<double> xg = VecX<double>::Zero(a.nx());
    xg.head(a.nq()) = goalConfiguration(task.problem(), 0);
    AgentOcp& ocp = ctrl_->ocp();
    ocp.input().x0 = xg;
    ocp.updateInputReference();
    ocp.setTerminalWeight(lqrTerminalWeight(ocp, xg, ocp.input().u_ref));
  }
  for (const RobotModel& r : team.robots) rdata_.emplace_back(r);
  if (id == 0)
    for (const CoupledAgentModel& a : task.agents())
      pose_ad_.push_back(std::make_unique<CoupledAgentDataTpl<AD>>(a));
  u_ = VecT<double>::Zero(team.m());
  goal_ = task.x_des();
  w_hat_ = VecT<double>::Zero(team.m());
  u_model_ = u_;
}

void DecentralizedAgent::setGoal(const VecT<double>& x_des) {
  if (x_des.size() != task_->team().m())
    throw std::invalid_argument("agent " + std::to_string(id_ + 1) + ": a goal of " +
                                std::to_string(x_des.size()) + " coordinates, " +
                                std::to_string(task_->team().m()) + " expected");
  goal_ = x_des;
}

void DecentralizedAgent::reconfigure(const TeamConfiguration& cfg,
                                     std::unique_ptr<NlpSolver> solver, const Eigen::VectorXd& x) {
  const TeamModel& team = task_->team();
  cfg.validate(team.agents());
  cfg_ = cfg;
  conf_ = configureAgent(*task_, cfg_, id_);
  CoupledAgentModel model = task_->agents()[static_cast<std::size_t>(id_)];
  model.c = conf_.c;
  ctrl_ = std::make_unique<AgentController>(id_, model, conf_.settings, std::move(solver), *pool_);
  if (!cfg_.passive.empty() && !load_data_) load_data_ = std::make_unique<TeamData>(team);
  updateLoad(x);
  if (isLeader() && pose_ad_.empty())
    for (const CoupledAgentModel& a : task_->agents())
      pose_ad_.push_back(std::make_unique<CoupledAgentDataTpl<AD>>(a));
  if (isLeader() && conf_.settings.lqr_terminal_weight) {
    // the leader's equilibrium at the goal, with its new share and the passive robots' load at
    // the goal (the whole team at its goal configurations, at rest: where P is the cost-to-go)
    AgentOcp& ocp = ctrl_->ocp();
    if (!cfg_.passive.empty()) {
      std::vector<VecJ<double>> qg;
      for (int l = 0; l < team.agents(); ++l) qg.push_back(goalConfiguration(task_->problem(), l));
      ocp.setLoad(conf_.c, passiveLoad(team, *load_data_, teamState(team, qg), cfg_.passive));
    }
    const CoupledAgentModel& a = ocp.model();
    VecX<double> xg = VecX<double>::Zero(a.nx());
    xg.head(a.nq()) = goalConfiguration(task_->problem(), id_);
    ocp.input().x0 = xg;
    ocp.updateInputReference();
    ocp.setTerminalWeight(lqrTerminalWeight(ocp, xg, ocp.input().u_ref));
    updateLoad(x);  // the load measured now for the first step
  }
  has_last_ = false;  // the offset-free estimate restarts with the new model
}

void DecentralizedAgent::updateLoad(const Eigen::VectorXd& x) {
  if (cfg_.passive.empty()) {
    if (!ctrl_->ocp().model().load.empty()) ctrl_->ocp().setLoad(conf_.c, PassiveLoad{});
    return;
  }
  ctrl_->ocp().setLoad(conf_.c, passiveLoad(task_->team(), *load_data_, x, cfg_.passive));
}

void DecentralizedAgent::setInput(const VecT<double>& u) {
  u_ = u;
  u_model_ = u_ + w_hat_;
}

void DecentralizedAgent::setTeamInputs(const std::vector<VecT<double>>& u) {
  if (!u.empty() && static_cast<int>(u.size()) != task_->numAgents())
    throw std::invalid_argument("agent " + std::to_string(id_ + 1) + ": " +
                                std::to_string(u.size()) + " team inputs for " +
                                std::to_string(task_->numAgents()) + " agents");
  team_u_.resize(u.size());
  for (std::size_t i = 0; i < u.size(); ++i) team_u_[i] = u[i];
}

void DecentralizedAgent::measureTeam(const Eigen::VectorXd& x) {
  const TeamModel& team = task_->team();
  const int N = team.agents();
  q_.resize(static_cast<std::size_t>(N));
  volumes_.resize(static_cast<std::size_t>(N));
  for (int l = 0; l < N; ++l)
    q_[static_cast<std::size_t>(l)] =
        x.segment(team.stateOffset(l), team.robots[static_cast<std::size_t>(l)].nq());
  for (int l = 0; l < N; ++l)
    volumes_[static_cast<std::size_t>(l)] =
        volumesAt(team.robots[static_cast<std::size_t>(l)], rdata_[static_cast<std::size_t>(l)],
                  q_[static_cast<std::size_t>(l)]);
  // volumesAt ran forwardKinematics on this agent's workspace at its q
  const auto ui = static_cast<std::size_t>(id_);
  const RobotData& ri = rdata_[ui];
  p_O_ = ri.p_E + ri.R_E * team.grasps[ui].p_EO;
  R_O_ = ri.R_E * team.grasps[ui].R_EO;
}

void DecentralizedAgent::estimateDisturbance(AgentOcpInput& in) {
  const double dgain = task_->controller().disturbance_gain;
  if (has_last_) {
    // one-step prediction error of the agent's own model, least squares in w
    const VecX<double> x_pred = ctrl_->ocp().integrate(x_last_, u_model_);
    ctrl_->ocp().stageJacobians(x_last_, u_model_, A_stage_, B_stage_);
    const Eigen::VectorXd dx = Eigen::VectorXd(in.x0 - x_pred);
    const Eigen::MatrixXd BtB = B_stage_.transpose() * B_stage_;
    const Eigen::VectorXd dw =
        (BtB + 1e-12 * BtB.trace() * Eigen::MatrixXd::Identity(BtB.rows(), BtB.cols()))
            .ldlt()
            .solve(B_stage_.transpose() * dx);
    w_hat_ += dgain * dw;
  }
  x_last_ = in.x0;
  has_last_ = true;
  in.u_prev = u_model_;  // the OCP plans model inputs
}

void DecentralizedAgent::setOthersVolumes(AgentOcpInput& in, int j,
                                          const PredictionOf& prediction_of) {
  const TeamModel& team = task_->team();
  const int N = team.agents();
  const int H = task_->settingsOf(0).horizon;
  const int i = id_;
  const int priority = cfg_.priorityOf(i);
  const bool carry = task_->controller().carry_lower_priority_volumes;
  in.others.assign(static_cast<std::size_t>(H + 1), {});
  in.carried_others.clear();
  if (carry)  // lower-priority and passive agents' volumes at t_j in this agent's object frame
    for (int l = 0; l < N; ++l) {
      const int pl = cfg_.priorityOf(l);
      if (l != i && !(pl >= 0 && pl < priority))
        appendInObjectFrame(volumes_[static_cast<std::size_t>(l)], p_O_, R_O_, in.carried_others);
    }
  for (int k = 0; k <= H; ++k) {
    for (int l = 0; l < N; ++l) {
      if (l == i) continue;
      const auto ul = static_cast<std::size_t>(l);
      auto& others_k = in.others[static_cast<std::size_t>(k)];
      const int pl = cfg_.priorityOf(l);
      if (pl >= 0 && pl < priority) {  // higher priority: its transmitted prediction at node k
        const Prediction* p = prediction_of(l);
        const auto vk =
            volumesAt(team.robots[ul], rdata_[ul],
                      p ? p->q_hat[shiftedNode(k, p->sample, j, p->q_hat.size())] : q_[ul]);
        others_k.insert(others_k.end(), vk.begin(), vk.end());
      } else if (!carry) {  // lower priority or passive: its current state (the paper's rule)
        others_k.insert(others_k.end(), volumes_[ul].begin(), volumes_[ul].end());
      }
    }
  }
}

void DecentralizedAgent::setCarriedRows(AgentOcpInput& in, const Eigen::VectorXd& x) {
  const TeamTask& task = *task_;
  const TeamModel& team = task.team();
  const AgentOcpSettings& settings = ctrl_->ocp().settings();
  if (!settings.follower_arm_speed_limits.empty() && settings.follower_models.empty()) {
    in.follower_rate_maps.clear();
    for (const int l : conf_.carried) {  // live followers by priority, then passive robots
      const auto ul = static_cast<std::size_t>(l);
      const RobotModel& rl = team.robots[ul];
      RobotData& dl = rdata_[ul];
      forwardKinematics(rl, dl, q_[ul]);
      computeJacobian(rl, dl);
      GraspKinematicsTpl<double> gk;
      computeGraspKinematics(rl, team.object, team.grasps[ul], dl, VecJ<double>::Zero(rl.nq()), gk);
      const Eigen::MatrixXd Jt = gk.J_iO * dl.J;
      const Eigen::MatrixXd pinv = Jt.transpose() * (Jt * Jt.transpose()).inverse();
      Eigen::MatrixXd A(static_cast<Eigen::Index>(rl.arm_joints.size()), team.m());
      for (std::size_t a = 0; a < rl.arm_joints.size(); ++a)
        A.row(static_cast<Eigen::Index>(a)) = pinv.row(rl.arm_joints[a]);
      in.follower_rate_maps.push_back(A);
    }
  }
  // the inputs the followers applied, which their wrench-rate rows start from (or estimated)
  in.follower_u_prev.clear();
  if (!settings.follower_du_max.empty() && !team_u_.empty())
    for (const int l : conf_.carried)
      in.follower_u_prev.push_back(team_u_[static_cast<std::size_t>(l)]);
  if (!settings.follower_models.empty()) {
    // exact follower rows: the carried robots' measured configurations seed the OCP's inverse
    // kinematics at the nodes
    in.follower_q.clear();
    for (const int l : conf_.carried) in.follower_q.push_back(q_[static_cast<std::size_t>(l)]);
  } else if (!settings.follower_q_lower.empty()) {
    // followers' joint positions implied by the object pose, first order about t_j
    in.follower_q.clear();
    in.follower_pose_maps.clear();
    for (const int l : conf_.carried) {
      const auto ul = static_cast<std::size_t>(l);
      const int nl = team.robots[ul].nq();
      VecT<double> xo, vo;
      MatD dx, dv;
      objectStateDerivatives(task.agents()[ul], *pose_ad_[ul],
                             VecX<double>(x.segment(team.stateOffset(l), 2 * nl)), xo, vo, dx, dv);
      const Eigen::MatrixXd Jq = dx.leftCols(nl);
      in.follower_q.push_back(q_[ul]);
      in.follower_pose_maps.push_back(Jq.completeOrthogonalDecomposition().pseudoInverse());
    }
    in.x_O0 = objectCoordinates<double>(team.object, Vec3<double>(p_O_), Mat3<double>(R_O_));
  }
  if (settings.num_attached_volumes > 0) {
    // followers' (and passive robots') current volumes in the object frame of the leader's
    // kinematics
    in.attached.clear();
    for (const int l : conf_.carried)
      appendInObjectFrame(volumes_[static_cast<std::size_t>(l)], p_O_, R_O_, in.attached);
  }
}

void DecentralizedAgent::setReference(AgentOcpInput& in, int j, const Prediction* leader_plan,
                                      const VecT<double>* hold_pose) const {
  const int H = task_->settingsOf(0).horizon;
  if (hold_pose != nullptr) {
    in.ref_x_O.assign(static_cast<std::size_t>(H + 1), *hold_pose);
    in.ref_v_O.assign(static_cast<std::size_t>(H + 1), VecT<double>::Zero(task_->team().m()));
    return;
  }
  if (leader_plan == nullptr)
    throw std::invalid_argument("agent " + std::to_string(id_ + 1) +
                                ": a follower needs the leader's plan");
  in.ref_x_O = shiftedTrajectory(leader_plan->x_O, leader_plan->sample, j);
  in.ref_v_O = shiftedTrajectory(leader_plan->v_O, leader_plan->sample, j);
}

AgentStepResult DecentralizedAgent::step(int j, double /*t*/, const Eigen::VectorXd& x,
                                         const PredictionOf& prediction_of,
                                         const Prediction* leader_plan,
                                         const VecT<double>* hold_pose) {
  const TeamTask& task = *task_;
  const TeamModel& team = task.team();
  const int i = id_;
  const auto ui = static_cast<std::size_t>(i);
  const bool leader = isLeader();
  if (cfg_.priorityOf(i) < 0)
    throw std::logic_error("agent " + std::to_string(i + 1) + " stepped while not live (" +
                           cfg_.describe() + ")");
  if (!cfg_.passive.empty()) updateLoad(x);
  measureTeam(x);
  AgentOcpInput& in = ctrl_->ocp().input();
  const int n = team.robots[ui].nq();
  in.x0 = x.segment(team.stateOffset(i), 2 * n);
  in.u_prev = u_;
  const double dgain = task.controller().disturbance_gain;
  if (dgain > 0.0) estimateDisturbance(in);
  in.x_des = hold_pose != nullptr && leader ? *hold_pose : goal_;
  in.obstacles = task.obstacles();
  setOthersVolumes(in, j, prediction_of);
  if (leader)
    setCarriedRows(in, x);
  else
    setReference(in, j, leader_plan, hold_pose);
  team_u_.clear();                    // setTeamInputs holds for one step
  const VecT<double> u_applied = u_;  // the input applied over the last interval
  const AgentStepResult r = ctrl_->step();
  u_ = r.u;
  if (dgain > 0.0) {
    // the compensated input u - w stays in the set U_i: its rate from the input applied last
    // (the OCP bounds the model input's rate, and w changes between samples), then its box
    const AgentOcpSettings& settings = ctrl_->ocp().settings();
    u_ = withinInputSet(r.u - w_hat_, u_applied, settings.u_max, settings.du_max * settings.dt);
    u_model_ = u_ + w_hat_;
  }
  return r;
}

std::vector<VecT<double>> DecentralizedAgent::plannedInputs() const {
  std::vector<VecT<double>> inputs = ctrl_->plannedInputs();
  if (task_->controller().disturbance_gain > 0.0) {
    const Eigen::VectorXd& u_max = task_->settingsOf(id_).u_max;
    for (VecT<double>& u : inputs) u = VecT<double>(u - w_hat_).cwiseMax(-u_max).cwiseMin(u_max);
  }
  return inputs;
}

VecT<double> DecentralizedAgent::objectPose(const Eigen::VectorXd& x) {
  const TeamModel& team = task_->team();
  RobotData& r0 = rdata_[0];
  forwardKinematics(team.robots[0], r0, VecJ<double>(x.segment(0, team.robots[0].nq())));
  return objectCoordinates<double>(team.object, Vec3<double>(r0.p_E + r0.R_E * team.grasps[0].p_EO),
                                   Mat3<double>(r0.R_E * team.grasps[0].R_EO));
}

AgentStepResult DecentralizedAgent::brake(const Eigen::VectorXd& x) {
  const TeamModel& team = task_->team();
  const int n = team.robots[static_cast<std::size_t>(id_)].nq();
  AgentOcpInput& in = ctrl_->ocp().input();
  in.x0 = x.segment(team.stateOffset(id_), 2 * n);
  in.u_prev = u_;
  const AgentStepResult r = ctrl_->brake();
  u_ = r.u;
  u_model_ = u_ + w_hat_;
  return r;
}

}  // namespace cotrans
