#include "cotrans/sim/decentralized_agent.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <utility>

namespace cotrans {

namespace {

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

VecJ<double> goalConfiguration(const Scenario& sc, int i) {
  const CoupledAgentModel& a = sc.agents()[static_cast<std::size_t>(i)];
  RobotData d(a.robot);
  forwardKinematics(a.robot, d, sc.q0()[static_cast<std::size_t>(i)]);
  Eigen::Vector3d p_ref = d.p_E + d.R_E * a.grasp.p_EO, p_goal;
  Eigen::Matrix3d R_ref = d.R_E * a.grasp.R_EO, R_goal;
  poseFromObjectCoordinates(a.object, sc.x_des(), p_ref, R_ref, p_goal, R_goal);
  const IkResult ik = inverseKinematics(a.robot, a.object, a.grasp, p_goal, R_goal,
                                        sc.q0()[static_cast<std::size_t>(i)], d);
  if (!ik.converged)
    throw std::runtime_error("agent " + std::to_string(i + 1) +
                             ": no inverse kinematics for the goal pose");
  return ik.q;
}

DecentralizedAgent::DecentralizedAgent(const Scenario& sc, int id,
                                       std::unique_ptr<NlpSolver> solver, WorkerPool& pool)
    : sc_(sc), pool_(&pool), id_(id) {
  const TeamModel& team = sc.team();
  if (id < 0 || id >= team.agents())
    throw std::invalid_argument("agent id " + std::to_string(id + 1) + ": 1.." +
                                std::to_string(team.agents()) + " expected");
  cfg_ = TeamConfiguration::initial(team.agents());
  conf_ = configureAgent(sc, cfg_, id);
  ctrl_ = std::make_unique<AgentController>(id, sc.agents()[static_cast<std::size_t>(id)],
                                            sc.settingsOf(id), std::move(solver), pool);
  if (id == 0 && sc.settingsOf(0).lqr_terminal_weight) {
    // the leader's equilibrium at the goal: at rest, holding its share against gravity
    const CoupledAgentModel& a = sc.agents()[0];
    VecX<double> xg = VecX<double>::Zero(a.nx());
    xg.head(a.nq()) = goalConfiguration(sc, 0);
    AgentOcp& ocp = ctrl_->ocp();
    ocp.input().x0 = xg;
    ocp.updateInputReference();
    ocp.setTerminalWeight(lqrTerminalWeight(ocp, xg, ocp.input().u_ref));
  }
  for (const RobotModel& r : team.robots) rdata_.emplace_back(r);
  if (id == 0)
    for (const CoupledAgentModel& a : sc.agents())
      pose_ad_.push_back(std::make_unique<CoupledAgentDataTpl<AD>>(a));
  u_ = VecT<double>::Zero(team.m());
  w_hat_ = VecT<double>::Zero(team.m());
  u_model_ = u_;
}

void DecentralizedAgent::reconfigure(const TeamConfiguration& cfg,
                                     std::unique_ptr<NlpSolver> solver, const Eigen::VectorXd& x) {
  const TeamModel& team = sc_.team();
  cfg.validate(team.agents());
  cfg_ = cfg;
  conf_ = configureAgent(sc_, cfg_, id_);
  CoupledAgentModel model = sc_.agents()[static_cast<std::size_t>(id_)];
  model.c = conf_.c;
  ctrl_ = std::make_unique<AgentController>(id_, model, conf_.settings, std::move(solver), *pool_);
  if (!cfg_.passive.empty() && !load_data_) load_data_ = std::make_unique<TeamData>(team);
  updateLoad(x);
  if (isLeader() && pose_ad_.empty())
    for (const CoupledAgentModel& a : sc_.agents())
      pose_ad_.push_back(std::make_unique<CoupledAgentDataTpl<AD>>(a));
  if (isLeader() && conf_.settings.lqr_terminal_weight) {
    // the leader's equilibrium at the goal, with its new share and the passive robots' load at
    // the goal (the whole team at its goal configurations, at rest: where P is the cost-to-go)
    AgentOcp& ocp = ctrl_->ocp();
    if (!cfg_.passive.empty()) {
      std::vector<VecJ<double>> qg;
      for (int l = 0; l < team.agents(); ++l) qg.push_back(goalConfiguration(sc_, l));
      ocp.setLoad(conf_.c, passiveLoad(team, *load_data_, teamState(team, qg), cfg_.passive));
    }
    const CoupledAgentModel& a = ocp.model();
    VecX<double> xg = VecX<double>::Zero(a.nx());
    xg.head(a.nq()) = goalConfiguration(sc_, id_);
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
  ctrl_->ocp().setLoad(conf_.c, passiveLoad(sc_.team(), *load_data_, x, cfg_.passive));
}

void DecentralizedAgent::setInput(const VecT<double>& u) {
  u_ = u;
  u_model_ = u_ + w_hat_;
}

AgentStepResult DecentralizedAgent::step(int j, double /*t*/, const Eigen::VectorXd& x,
                                         const PredictionOf& prediction_of,
                                         const Prediction* leader_plan,
                                         const VecT<double>* hold_pose) {
  const Scenario& sc = sc_;
  const TeamModel& team = sc.team();
  const int N = team.agents();
  const int H = sc.settingsOf(0).horizon;
  const int i = id_;
  const auto ui = static_cast<std::size_t>(i);
  const bool leader = isLeader();
  const int priority = cfg_.priorityOf(i);
  if (priority < 0)
    throw std::logic_error("agent " + std::to_string(i + 1) + " stepped while not live (" +
                           cfg_.describe() + ")");
  if (!cfg_.passive.empty()) updateLoad(x);
  std::vector<VecJ<double>> q(static_cast<std::size_t>(N));
  for (int l = 0; l < N; ++l)
    q[static_cast<std::size_t>(l)] =
        x.segment(team.stateOffset(l), team.robots[static_cast<std::size_t>(l)].nq());
  std::vector<std::vector<WorldEllipsoid<double>>> current(static_cast<std::size_t>(N));
  for (int l = 0; l < N; ++l)
    current[static_cast<std::size_t>(l)] =
        volumesAt(team.robots[static_cast<std::size_t>(l)], rdata_[static_cast<std::size_t>(l)],
                  q[static_cast<std::size_t>(l)]);
  AgentOcpInput& in = ctrl_->ocp().input();
  const int n = team.robots[ui].nq();
  in.x0 = x.segment(team.stateOffset(i), 2 * n);
  in.u_prev = u_;
  const double dgain = sc.spec().controller.disturbance_gain;
  if (dgain > 0.0) {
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
  in.x_des = hold_pose != nullptr && leader ? *hold_pose : sc.x_des();
  in.obstacles = sc.obstacles();
  in.others.assign(static_cast<std::size_t>(H + 1), {});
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
                      p ? p->q_hat[shiftedNode(k, p->sample, j, p->q_hat.size())] : q[ul]);
        others_k.insert(others_k.end(), vk.begin(), vk.end());
      } else {  // lower priority or passive: its current state
        others_k.insert(others_k.end(), current[ul].begin(), current[ul].end());
      }
    }
  }
  const AgentOcpSettings& settings = ctrl_->ocp().settings();
  if (leader && !settings.follower_arm_speed_limits.empty() && settings.follower_models.empty()) {
    in.follower_rate_maps.clear();
    for (const int l : conf_.carried) {  // live followers by priority, then passive robots
      const auto ul = static_cast<std::size_t>(l);
      const RobotModel& rl = team.robots[ul];
      RobotData& dl = rdata_[ul];
      forwardKinematics(rl, dl, q[ul]);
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
  if (leader && !settings.follower_models.empty()) {
    // exact follower rows: the carried robots' measured configurations seed the OCP's inverse
    // kinematics at the nodes
    in.follower_q.clear();
    for (const int l : conf_.carried) in.follower_q.push_back(q[static_cast<std::size_t>(l)]);
  } else if (leader && !settings.follower_q_lower.empty()) {
    // followers' joint positions implied by the object pose, first order about t_j
    in.follower_q.clear();
    in.follower_pose_maps.clear();
    for (const int l : conf_.carried) {
      const auto ul = static_cast<std::size_t>(l);
      const int nl = team.robots[ul].nq();
      VecT<double> xo, vo;
      MatD dx, dv;
      objectStateDerivatives(sc.agents()[ul], *pose_ad_[ul],
                             VecX<double>(x.segment(team.stateOffset(l), 2 * nl)), xo, vo, dx, dv);
      const Eigen::MatrixXd Jq = dx.leftCols(nl);
      in.follower_q.push_back(q[ul]);
      in.follower_pose_maps.push_back(Jq.completeOrthogonalDecomposition().pseudoInverse());
    }
    RobotData& r0 = rdata_[ui];
    forwardKinematics(team.robots[ui], r0, q[ui]);
    in.x_O0 =
        objectCoordinates<double>(team.object, Vec3<double>(r0.p_E + r0.R_E * team.grasps[ui].p_EO),
                                  Mat3<double>(r0.R_E * team.grasps[ui].R_EO));
  }
  if (leader && settings.num_attached_volumes > 0) {
    // followers' (and passive robots') current volumes in the object frame of the leader's
    // kinematics
    RobotData& r0 = rdata_[ui];
    forwardKinematics(team.robots[ui], r0, q[ui]);
    const Eigen::Vector3d p_O = r0.p_E + r0.R_E * team.grasps[ui].p_EO;
    const Eigen::Matrix3d R_O = r0.R_E * team.grasps[ui].R_EO;
    in.attached.clear();
    for (const int l : conf_.carried)
      for (const WorldEllipsoid<double>& v : current[static_cast<std::size_t>(l)]) {
        WorldEllipsoid<double> a;
        a.c = R_O.transpose() * (v.c - p_O);
        a.Sigma = R_O.transpose() * v.Sigma * R_O;
        in.attached.push_back(a);
      }
  }
  if (!leader && hold_pose != nullptr) {
    in.ref_x_O.assign(static_cast<std::size_t>(H + 1), *hold_pose);
    in.ref_v_O.assign(static_cast<std::size_t>(H + 1), VecT<double>::Zero(team.m()));
  } else if (!leader) {
    if (leader_plan == nullptr)
      throw std::invalid_argument("agent " + std::to_string(i + 1) +
                                  ": a follower needs the leader's plan");
    in.ref_x_O = shiftedTrajectory(leader_plan->x_O, leader_plan->sample, j);
    in.ref_v_O = shiftedTrajectory(leader_plan->v_O, leader_plan->sample, j);
  }
  const VecT<double> u_applied = u_;  // the input applied over the last interval
  const AgentStepResult r = ctrl_->step();
  u_ = r.u;
  if (dgain > 0.0) {
    // the compensated input u - w stays in the set U_i: its rate from the input applied last
    // (the OCP bounds the model input's rate, and w changes between samples), then its box
    u_ = withinInputSet(r.u - w_hat_, u_applied, settings.u_max, settings.du_max * settings.dt);
    u_model_ = u_ + w_hat_;
  }
  return r;
}

std::vector<VecT<double>> DecentralizedAgent::plannedInputs() const {
  std::vector<VecT<double>> inputs = ctrl_->plannedInputs();
  if (sc_.spec().controller.disturbance_gain > 0.0) {
    const Eigen::VectorXd& u_max = sc_.settingsOf(id_).u_max;
    for (VecT<double>& u : inputs) u = VecT<double>(u - w_hat_).cwiseMax(-u_max).cwiseMin(u_max);
  }
  return inputs;
}

VecT<double> DecentralizedAgent::objectPose(const Eigen::VectorXd& x) {
  const TeamModel& team = sc_.team();
  RobotData& r0 = rdata_[0];
  forwardKinematics(team.robots[0], r0, VecJ<double>(x.segment(0, team.robots[0].nq())));
  return objectCoordinates<double>(team.object, Vec3<double>(r0.p_E + r0.R_E * team.grasps[0].p_EO),
                                   Mat3<double>(r0.R_E * team.grasps[0].R_EO));
}

AgentStepResult DecentralizedAgent::brake(const Eigen::VectorXd& x) {
  const TeamModel& team = sc_.team();
  const int n = team.robots[static_cast<std::size_t>(id_)].nq();
  AgentOcpInput& in = ctrl_->ocp().input();
  in.x0 = x.segment(team.stateOffset(id_), 2 * n);
  in.u_prev = u_;
  const AgentStepResult r = ctrl_->brake();
  u_ = r.u;
  u_model_ = u_ + w_hat_;
  return r;
}

PlantFallback::PlantFallback(const Scenario& sc, int id, WorkerPool& pool)
    : sc_(sc), pool_(&pool), id_(id) {}

void PlantFallback::followPlan(int j, VecT<double>& u) const {
  const VecT<double>* planned = keeper_.inputAt(j);
  if (planned == nullptr)
    throw std::logic_error("PlantFallback::followPlan: no plan for instant j");
  // within U_i around the input applied last: a no-op along one plan (its inputs keep the rate
  // bound from each other), a clip when a newer plan (a late input's) replaces the one followed
  const AgentOcpSettings& st = sc_.settingsOf(id_);
  u = withinInputSet(*planned, u, st.u_max, st.du_max * st.dt);
}

PlantFallback::Kind PlantFallback::apply(int j, const Eigen::VectorXd& x, VecT<double>& u,
                                         bool allow_plan) {
  if (allow_plan && hasPlan(j)) {
    followPlan(j, u);
    return Kind::kPlanKeeper;
  }
  // a stop starts: the plans kept so far (and late ones made before now) assumed no stop
  if (last_stop_ != j - 1 || stopped_at_ < 0) stopped_at_ = j;
  keeper_.clear();
  if (!stop_)
    // one real-time iteration per instant, warm-started from the last: a bounded cost whatever
    // the agents' solver (the plant's own computation must fit in its period when paced)
    stop_ =
        std::make_unique<DecentralizedAgent>(sc_, id_, makeSolver("sqp-rti", sc_.solver()), *pool_);
  DecentralizedAgent& a = *stop_;
  // its own plan aged while it was not used; the rate bound starts from the input applied
  if (last_stop_ >= 0 && j - last_stop_ > 1) a.elapse(j - last_stop_ - 1);
  last_stop_ = j;
  a.setInput(u);
  const VecT<double> pose = a.objectPose(x);
  const DecentralizedAgent::PredictionOf none = [](int) -> const Prediction* { return nullptr; };
  const AgentStepResult r = a.step(j, j * sc_.dt(), x, none, nullptr, &pose);
  u = a.u();
  return r.fallback && r.fallback_kind == FallbackKind::kBrake ? Kind::kBrake : Kind::kStop;
}

BrakeCheck::BrakeCheck(const Scenario& sc) : sc_(sc), plant_(sc.team()), td_(sc.team()) {
  cd_.reserve(sc.agents().size());
  for (const CoupledAgentModel& a : sc.agents()) cd_.emplace_back(a);
}

// A fallback's computation (only at instants with a robot without input): it allocates.
bool BrakeCheck::plansThenBrakeHold(int j, const Eigen::VectorXd& x,
                                    const std::vector<VecT<double>>& u,
                                    const std::vector<PlantFallback>& plant_side,
                                    const std::vector<char>& passive, int max_plan) {
  const TeamModel& team = sc_.team();
  const int N = team.agents();
  if (static_cast<int>(u.size()) != N || static_cast<int>(plant_side.size()) != N ||
      (!passive.empty() && static_cast<int>(passive.size()) != N))
    throw std::invalid_argument("BrakeCheck: one entry per robot expected");
  auto isPassive = [&](int i) { return !passive.empty() && passive[static_cast<std::size_t>(i)]; };
  report_ = ConstraintReport{};
  plan_instants_ = 0;
  brake_s_ = 0.0;
  plant_.reset(x);
  for (int i = 0; i < N; ++i) plant_.setPassive(i, isPassive(i));
  const int sub = static_cast<int>(std::lround(sc_.dt() / sc_.plant_dt()));
  std::vector<VecT<double>> v = u;
  bool braking = false;
  const int max_instants = plant_side.empty() ? 0
                                              : static_cast<int>(std::ceil(kMaxBrake / sc_.dt())) +
                                                    sc_.settingsOf(0).horizon;
  for (int k = 0; k <= max_instants; ++k) {
    const Eigen::VectorXd& xs = plant_.state();
    if (k >= max_plan) braking = true;
    if (!braking)
      for (int i = 0; i < N; ++i)
        if (!isPassive(i) && !plant_side[static_cast<std::size_t>(i)].hasPlan(j + k))
          braking = true;
    bool at_rest = braking;
    for (int i = 0; i < N; ++i) {
      const auto ui = static_cast<std::size_t>(i);
      if (isPassive(i)) continue;
      const int n = team.robots[ui].nq();
      const int off = team.stateOffset(i);
      if (at_rest && xs.segment(off + n, n).cwiseAbs().maxCoeff() >= kRest) at_rest = false;
      if (!braking) {
        plant_side[ui].followPlan(j + k, v[ui]);
      } else {
        const AgentOcpSettings& st = sc_.settingsOf(i);
        CoupledAgentData& d = cd_[ui];
        computeCoupledTerms(sc_.agents()[ui], d, xs.segment(off, n), xs.segment(off + n, n));
        v[ui] = brakingInput(gravityCompensatingInput(d), d.grasp.v_O, v[ui], st.u_max,
                             st.du_max * st.dt, st.brake_gain);
      }
    }
    if (at_rest) return true;
    if (braking)
      brake_s_ += sc_.dt();
    else
      ++plan_instants_;
    for (int s = 0; s < sub; ++s) {
      try {
        plant_.step(v, sc_.plant_dt());
      } catch (const std::runtime_error&) {
        return false;  // the predicted motion cannot go on (a singular configuration)
      }
      checkHardConstraints(sc_, td_, plant_.state(), (j + k) * sc_.dt() + (s + 1) * sc_.plant_dt(),
                           report_);
      if (!report_.allHeld()) return false;
    }
  }
  return false;  // not at rest within kMaxBrake
}

bool applyPlantFallbacks(int j, const Eigen::VectorXd& x, const std::vector<char>& missing,
                         std::vector<PlantFallback>& plant_side, std::vector<VecT<double>>& u,
                         std::vector<PlantFallback::Kind>& kinds, BrakeCheck* check,
                         const std::vector<char>& passive) {
  if (missing.size() != plant_side.size() || u.size() != plant_side.size() ||
      kinds.size() != plant_side.size())
    throw std::invalid_argument("applyPlantFallbacks: one entry per robot expected");
  bool every_plan = true, any_missing = false;
  for (std::size_t i = 0; i < missing.size(); ++i) {
    if (missing[i] && !plant_side[i].hasPlan(j)) every_plan = false;
    if (missing[i]) any_missing = true;
  }
  bool refused = false;
  if (every_plan && any_missing && check != nullptr &&
      !check->plansThenBrakeHold(j, x, u, plant_side, passive)) {
    // the plans end where the brake cannot keep every constraint: stop now, unless stopping now
    // is predicted to breach one sooner than the plans are (then the plans buy time, and the
    // test runs again at the next instant)
    const auto firstBreach = [&check]() {
      const ConstraintReport& r = check->lastReport();
      double t = std::numeric_limits<double>::infinity();
      for (const ConstraintViolation& v : r.violations) t = std::min(t, v.first_t);
      return t;
    };
    const double t_plans = firstBreach();
    const bool stop_holds = check->plansThenBrakeHold(j, x, u, plant_side, passive, 0);
    refused = stop_holds || firstBreach() >= t_plans;
    every_plan = !refused;
  }
  for (std::size_t i = 0; i < missing.size(); ++i)
    if (missing[i]) kinds[i] = plant_side[i].apply(j, x, u[i], every_plan);
  return refused;
}

const char* toString(PlantFallback::Kind k) {
  switch (k) {
    case PlantFallback::Kind::kPlanKeeper:
      return "plan-keeper";
    case PlantFallback::Kind::kStop:
      return "plant-stop";
    case PlantFallback::Kind::kBrake:
      return "plant-brake";
  }
  return "?";
}

InputSource inputSourceOf(PlantFallback::Kind kind) {
  switch (kind) {
    case PlantFallback::Kind::kPlanKeeper:
      return InputSource::kPlanKeeper;
    case PlantFallback::Kind::kStop:
      return InputSource::kPlantStop;
    case PlantFallback::Kind::kBrake:
      return InputSource::kPlantBrake;
  }
  return InputSource::kPlantBrake;
}

void countPlantInput(PlantFallback::Kind kind, TransportStats& ts) {
  if (kind == PlantFallback::Kind::kPlanKeeper)
    ++ts.plan_keeper_inputs;
  else if (kind == PlantFallback::Kind::kStop)
    ++ts.plant_stops;
  else
    ++ts.plant_brakes;
}

VecT<double> passiveWrench(const Scenario& sc, RobotData& d, int i, const Eigen::VectorXd& x) {
  const RobotModel& r = sc.team().robots[static_cast<std::size_t>(i)];
  const int n = r.nq(), off = sc.team().stateOffset(i);
  computeAgentTerms(r, d, VecJ<double>(x.segment(off, n)), VecJ<double>(x.segment(off + n, n)));
  return d.g;
}

}  // namespace cotrans
