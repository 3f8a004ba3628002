#include "cotrans/sim/closed_loop.hpp"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <exception>
#include <functional>
#include <numbers>
#include <optional>
#include <random>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "cotrans/agent/agent_controller.hpp"
#include "cotrans/agent/centralized_controller.hpp"
#include "cotrans/agent/team_configuration.hpp"
#include "cotrans/common/parallel.hpp"
#include "cotrans/model/distance.hpp"
#include "cotrans/model/mismatch.hpp"
#include "cotrans/sim/constraint_monitor.hpp"
#include "cotrans/sim/cost_unit.hpp"
#include "cotrans/sim/plant.hpp"
#include "cotrans/sim/plant_fallback.hpp"
#include "cotrans/solver/solver_factory.hpp"

namespace cotrans {

namespace {}  // namespace

void assignCostUnit(const Scenario& sc, RunResult& res) {
  if (res.agents.empty()) return;
  const std::vector<double> unit = agentEvaluationSeconds(sc);
  if (res.agents.size() == unit.size()) {
    for (std::size_t i = 0; i < unit.size(); ++i) res.agents[i].model_evaluation_s = unit[i];
    return;
  }
  double mean = 0.0;
  for (double v : unit) mean += v / static_cast<double>(unit.size());
  for (AgentRunStats& a : res.agents) a.model_evaluation_s = mean;
}

namespace {

// Below these values a pair's separation or clearance must be computed exactly; above them
// only a certified lower bound is needed (the run's minima so far, when the sample is not
// logged: a pair whose lower bound is above the run's minimum cannot change it).
struct ExactBelow {
  double obstacle_separation = 1e300, agent_separation = 1e300;
  double obstacle_clearance = 1e300, agent_clearance = 1e300;
};

// Lower bound of sigma = sqrt(F*) - 1: F* = max_lambda F(lambda) >= F(1/2).
double separationLowerBound(const WorldEllipsoid<double>& a, const WorldEllipsoid<double>& b) {
  const Eigen::Vector3d d = b.c - a.c;
  const Eigen::Matrix3d S = a.Sigma + b.Sigma;
  return std::sqrt(0.5 * d.dot(S.llt().solve(d))) - 1.0;
}

// Lower bound of the signed distance: the bounding spheres' (radius sqrt(tr Sigma) >= the
// largest semi-axis), since translating the pair apart by r_a + r_b - |d| separates it.
double clearanceLowerBound(const WorldEllipsoid<double>& a, const WorldEllipsoid<double>& b) {
  return (b.c - a.c).norm() - std::sqrt(a.Sigma.trace()) - std::sqrt(b.Sigma.trace());
}

// each hard state constraint against its true bound at time t, a breach added to the report
// (none: not checked)
struct BreachCheck {
  ConstraintReport* report;
  double t;
  void operator()(ConstraintKind kind, int agent, int other, int index, bool upper, double bound,
                  double value) const {
    if (report != nullptr && ConstraintReport::breached(value, bound, upper))
      report->add(kind, agent, other, index, upper, bound, value, t);
  }
};

// What the joint input check of a plant state needs beside the applied inputs (the sample's
// u): the previous interval's inputs and which robots were passive over this interval and the
// previous one (a passive robot's torque is its drives': not checked; its rate not at a switch)
struct JointInputContext {
  const std::vector<VecT<double>>* u_prev = nullptr;
  const std::vector<char>* passive = nullptr;
  const std::vector<char>* passive_before = nullptr;
};

bool flagged(const std::vector<char>* v, std::size_t i) {
  return v != nullptr && i < v->size() && (*v)[i] != 0;
}

// Problem 1's joint inputs of agent i at its measured state (after forwardKinematics and
// computeJacobian in rd): tau = J^T u + tau_bar and tau_dot (jointInputs) against their bounds
void measureJointInputs(const RobotModel& r, RobotData& rd, int i, double h, TrajectorySample& s,
                        const JointInputContext& ctx, const BreachCheck& check) {
  const auto ui = static_cast<std::size_t>(i);
  if (ctx.u_prev == nullptr || ui >= s.u.size() || ui >= ctx.u_prev->size() ||
      countJointInputRows(r) == 0 || flagged(ctx.passive, ui))
    return;
  const VecJ<double>& q = s.q[ui];
  const VecJ<double>& qd = s.qd[ui];
  if (r.nq() > r.m()) computeAgentTerms(r, rd, q, qd);  // the null-space torque
  VecJ<double> tau, tau_dot;
  jointInputs(r, rd, q, qd, s.u[ui], (*ctx.u_prev)[ui], h, tau, tau_dot);
  const bool rate = !flagged(ctx.passive_before, ui);
  for (int k = 0; k < r.nq(); ++k) {
    const Joint& jt = r.joints[static_cast<std::size_t>(k)];
    if (std::isfinite(jt.effort_limit)) {
      s.torque_margin = std::min(s.torque_margin, jt.effort_limit - std::abs(tau(k)));
      check(ConstraintKind::kTorque, i + 1, 0, k, true, jt.effort_limit, std::abs(tau(k)));
    }
    if (rate && std::isfinite(jt.effort_rate_limit)) {
      s.torque_rate_margin =
          std::min(s.torque_rate_margin, jt.effort_rate_limit - std::abs(tau_dot(k)));
      check(ConstraintKind::kTorqueRate, i + 1, 0, k, true, jt.effort_rate_limit,
            std::abs(tau_dot(k)));
    }
  }
}

// agent i's part of the sample: its state, object pose and error, singularity and arm-speed
// margins, joint limits (and the object's pitch, at i = 0), its joint inputs; its volumes into
// `vols`
void measureAgent(const Scenario& sc, TeamData& td, const Eigen::VectorXd& x, int i,
                  TrajectorySample& s, VecT<double>& x_O1, const BreachCheck& check,
                  const JointInputContext& ctx, std::vector<WorldEllipsoid<double>>& vols,
                  const VecT<double>& goal) {
  const TeamModel& team = sc.team();
  const auto ui = static_cast<std::size_t>(i);
  const RobotModel& r = team.robots[ui];
  const int n = r.nq();
  const int off = team.stateOffset(i);
  s.q[ui] = x.segment(off, n);
  s.qd[ui] = x.segment(off + n, n);
  RobotData& rd = td.robot[ui];
  forwardKinematics(r, rd, s.q[ui]);
  computeJacobian(r, rd);
  computeGraspKinematics(r, team.object, team.grasps[ui], rd, s.qd[ui], td.grasp[ui]);
  const VecT<double>& x_Oi = td.grasp[ui].x_O;
  if (i == 0) {
    x_O1 = x_Oi;
    s.x_O = x_Oi;
    s.v_O = td.grasp[ui].v_O;
  } else {
    s.grasp_inconsistency =
        std::max(s.grasp_inconsistency, objectTaskError(team.object.task, x_Oi, x_O1).norm());
  }
  VecE<double> e(2 * team.m());
  e.head(team.m()) = objectTaskError(team.object.task, x_Oi, goal);
  e.tail(team.m()) = td.grasp[ui].v_O;
  s.e[ui] = e;
  const double det_eps = sc.settingsOf(i).det_eps;
  const double det = std::abs((rd.J * rd.J.transpose()).determinant());
  s.singularity_margin = std::min(s.singularity_margin, det - det_eps);
  check(ConstraintKind::kSingularity, i + 1, 0, -1, false, det_eps, det);
  if (!r.arm_joints.empty() && std::isfinite(r.arm_speed_limit)) {
    double s2 = 0.0;
    for (int a : r.arm_joints) s2 += s.qd[ui](a) * s.qd[ui](a);
    s.arm_speed_margin = std::min(s.arm_speed_margin, r.arm_speed_limit - std::sqrt(s2));
    check(ConstraintKind::kArmSpeed, i + 1, 0, -1, true, r.arm_speed_limit, std::sqrt(s2));
  }
  if (check.report != nullptr)
    for (int k = 0; k < n; ++k) {
      const Joint& jt = r.joints[static_cast<std::size_t>(k)];
      if (std::isfinite(jt.lower))
        check(ConstraintKind::kJointPosition, i + 1, 0, k, false, jt.lower, s.q[ui](k));
      if (std::isfinite(jt.upper))
        check(ConstraintKind::kJointPosition, i + 1, 0, k, true, jt.upper, s.q[ui](k));
      if (std::isfinite(jt.velocity_limit))
        check(ConstraintKind::kJointSpeed, i + 1, 0, k, true, jt.velocity_limit,
              std::abs(s.qd[ui](k)));
    }
  if (i == 0)  // the object's pitch, where the pose has it: Euler angles are singular at pi/2
    for (int c = 0; c < team.object.m(); ++c)
      if (team.object.taskRow(c) == 4)
        check(ConstraintKind::kObjectPitch, 0, 0, c, true, std::numbers::pi / 2, std::abs(x_Oi(c)));
  measureJointInputs(r, rd, i, sc.dt(), s, ctx, check);
  vols = volumesAt(r, rd, s.q[ui]);
}

// a pair of volumes with their owners: obstacle pairs (agent, 0 = the object; 1-based
// obstacle), agent pairs (agent, other agent), both 1-based
struct VolumePair {
  const WorldEllipsoid<double>* first;
  const WorldEllipsoid<double>* second;
  int owner, other;
};

// The minimum over a group of pairs: a pair is computed exactly when its lower bound is below
// both the threshold and the group's minimum so far, else its bound (which cannot be the
// minimum) stands in. The pairs go in the order of their lower bounds, so that after the first
// exact values most of the others are settled by their bounds alone.
void minimumOverPairs(const std::vector<VolumePair>& pairs, double& sep, double& clear,
                      double sep_exact, double clear_exact, ConstraintKind kind,
                      const BreachCheck& check) {
  const std::size_t n = pairs.size();
  std::vector<double> sep_lb(n), clear_lb(n);
  std::vector<std::size_t> by_sep(n), by_clear(n);
  for (std::size_t k = 0; k < n; ++k) {
    sep_lb[k] = separationLowerBound(*pairs[k].first, *pairs[k].second);
    clear_lb[k] = clearanceLowerBound(*pairs[k].first, *pairs[k].second);
    by_sep[k] = by_clear[k] = k;
  }
  std::sort(by_sep.begin(), by_sep.end(),
            [&](std::size_t i, std::size_t j) { return sep_lb[i] < sep_lb[j]; });
  std::sort(by_clear.begin(), by_clear.end(),
            [&](std::size_t i, std::size_t j) { return clear_lb[i] < clear_lb[j]; });
  for (const std::size_t k : by_sep)
    sep = std::min(sep, sep_lb[k] < std::min(sep, sep_exact)
                            ? ellipsoidSeparation<double>(*pairs[k].first, *pairs[k].second)
                            : sep_lb[k]);
  for (const std::size_t k : by_clear)
    clear = std::min(clear, clear_lb[k] < std::min(clear, clear_exact)
                                ? ellipsoidSignedDistance(*pairs[k].first, *pairs[k].second)
                                : clear_lb[k]);
  // the minimum is exact when negative (clear_exact >= 0): only then can a pair be in breach,
  // and then every pair that may be is computed exactly (a breached run only)
  if (check.report != nullptr && ConstraintReport::breached(clear, 0.0, false))
    for (std::size_t k = 0; k < n; ++k) {
      if (!ConstraintReport::breached(clear_lb[k], 0.0, false)) continue;
      const double d = ellipsoidSignedDistance(*pairs[k].first, *pairs[k].second);
      check(kind, pairs[k].owner, pairs[k].other, -1, false, 0.0, d);
    }
}

// the clearances of the sample: the object and every agent volume against the obstacles, every
// two agents' volumes against each other; and the paper's obstacle function c(x_O)
void measureClearances(const Scenario& sc, const TeamData& td,
                       const std::vector<std::vector<WorldEllipsoid<double>>>& vols,
                       TrajectorySample& s, const ExactBelow& exact, const BreachCheck& check) {
  const TeamModel& team = sc.team();
  s.obstacle_separation = 1e9;
  s.agent_separation = 1e9;
  Eigen::Vector3d p_O;
  Eigen::Matrix3d R_O;
  p_O = td.grasp[0].p_O;
  R_O = td.grasp[0].R_O;
  const WorldEllipsoid<double> ov = objectVolume<double>(team.object, p_O, R_O);
  s.obstacle_clearance_m = 1e9;
  s.agent_clearance_m = 1e9;
  std::vector<VolumePair> obstacle_pairs, agent_pairs;
  std::vector<WorldEllipsoid<double>> obstacles_w;
  obstacles_w.reserve(sc.obstacles().size());
  for (const Ellipsoid& o : sc.obstacles()) obstacles_w.push_back(toWorld<double>(o));
  for (std::size_t o = 0; o < obstacles_w.size(); ++o) {
    const int ob = static_cast<int>(o) + 1;
    obstacle_pairs.push_back({&ov, &obstacles_w[o], 0, ob});
    for (std::size_t a = 0; a < vols.size(); ++a)
      for (const auto& v : vols[a])
        obstacle_pairs.push_back({&v, &obstacles_w[o], static_cast<int>(a) + 1, ob});
  }
  for (std::size_t a = 0; a < vols.size(); ++a)
    for (std::size_t b = a + 1; b < vols.size(); ++b)
      for (const auto& va : vols[a])
        for (const auto& vb : vols[b])
          agent_pairs.push_back({&va, &vb, static_cast<int>(a) + 1, static_cast<int>(b) + 1});
  minimumOverPairs(obstacle_pairs, s.obstacle_separation, s.obstacle_clearance_m,
                   exact.obstacle_separation, exact.obstacle_clearance,
                   ConstraintKind::kObstacleClearance, check);
  minimumOverPairs(agent_pairs, s.agent_separation, s.agent_clearance_m, exact.agent_separation,
                   exact.agent_clearance, ConstraintKind::kAgentClearance, check);
  s.obstacle_function = 0.0;
  if (!sc.obstacles().empty()) {
    const Ellipsoid& o = sc.obstacles().front();
    const double r2 = o.semi_axes.x() * o.semi_axes.x();
    s.obstacle_function = r2 - (p_O - o.center).squaredNorm();
  }
}

// every constraint margin of the plant's current state; pairs whose certified lower bounds are
// at or above `exact` are left at those bounds
// `report` (optional): every hard state constraint checked against its true bound, each breach
// recorded. The clearance thresholds in `exact` must then be >= 0, so that a group's minimum
// is exact whenever it is negative.
void measure(const Scenario& sc, TeamData& td, const Eigen::VectorXd& x,
             const std::vector<VecT<double>>& u, double t, TrajectorySample& s,
             const ExactBelow& exact = {}, ConstraintReport* report = nullptr,
             const JointInputContext& ctx = {}, const VecT<double>* goal = nullptr) {
  const int N = sc.team().agents();
  const BreachCheck check{report, t};
  s.t = t;
  s.q.resize(static_cast<std::size_t>(N));
  s.qd.resize(static_cast<std::size_t>(N));
  s.e.resize(static_cast<std::size_t>(N));
  s.u = u;
  std::vector<std::vector<WorldEllipsoid<double>>> vols(static_cast<std::size_t>(N));
  s.singularity_margin = 1e9;
  s.arm_speed_margin = 1e9;
  s.torque_margin = 1e9;
  s.torque_rate_margin = 1e9;
  s.grasp_inconsistency = 0.0;
  VecT<double> x_O1;
  for (int i = 0; i < N; ++i)
    measureAgent(sc, td, x, i, s, x_O1, check, ctx, vols[static_cast<std::size_t>(i)],
                 goal != nullptr ? *goal : sc.x_des());
  measureClearances(sc, td, vols, s, exact, check);
}

}  // namespace

void checkHardConstraints(const Scenario& sc, TeamData& td, const Eigen::VectorXd& x, double t,
                          ConstraintReport& report) {
  TrajectorySample s;
  measure(sc, td, x, {}, t, s, {0.0, 0.0, 0.0, 0.0}, &report);
}

namespace {

// The plant and the measurements shared by every controller: at each sampling instant the
// controller sets the inputs from the measured state, then the plant integrates the
// closed-chain dynamics at its finer step with tau_i = J_i(q_i)^T u_i recomputed every step,
// and every constraint margin is recorded at every plant step.
}  // namespace

// The state of a closed loop between its steps: what simulate() kept in locals before the loop
// became an object. The two intervals' background tasks point into this object: it never moves.
struct ClosedLoop::Impl {
  // One sampling interval for the worker: its inputs and the plant states of its steps. The
  // worker adds the interval's closed-loop cost (at the state of t_j, the last one measured)
  // and measures every state; intervals are measured in order (the exact-below thresholds and
  // the convergence clock depend on it), while the loop goes on with the next interval.
  struct Interval {
    std::vector<VecT<double>> u;
    std::vector<Eigen::VectorXd> x;
    std::vector<double> t;
    std::vector<char> log;
    std::vector<std::optional<WeldViolation>> weld;
    /// per agent: its robot passive over this interval, and over the previous one
    std::vector<char> passive, passive_before;
    int n = 0;
    double t0 = 0.0;    ///< t_j, the sampling instant the inputs were applied at
    VecT<double> goal;  ///< the object goal in effect over the interval (TeamController::goal)
    BackgroundTask task;
    std::function<void()> body;
    std::exception_ptr error;
    static void run(void* ctx) {
      auto& iv = *static_cast<Interval*>(ctx);
      try {
        iv.body();
      } catch (...) {
        iv.error = std::current_exception();
      }
    }
  };

  Impl(const Scenario& scenario, const ClosedLoopOptions& opts)
      : sc(scenario),
        options(opts),
        td(scenario.team()),
        pool(opts.pool != nullptr ? *opts.pool : WorkerPool::instance()) {}
  ~Impl() { waitAll(); }
  Impl(const Impl&) = delete;
  Impl& operator=(const Impl&) = delete;

  void reset(RunResult init);
  bool step(TeamController& controller);
  void finishAll();
  // tells options.on_progress of the instant just done (the object's error at x)
  void reportProgress();
  void waitAll() {  // no task outlives the intervals, also when a controller threw
    for (Interval& i : intervals) pool.wait(i.task);
  }
  void finish(Interval& iv) {
    pool.wait(iv.task);
    if (iv.error) std::rethrow_exception(std::exchange(iv.error, nullptr));
  }
  // the margins of one plant state (measured on a worker, below, except the first)
  void record(const Eigen::VectorXd& xs, double ts, const std::vector<VecT<double>>& us,
              const std::optional<WeldViolation>& w, bool log, const JointInputContext& ctx = {},
              const VecT<double>* x_des = nullptr);
  // the interval's cost and input checks, then its states' margins (the worker's task)
  void measureInterval(const Interval& iv);

  const Scenario& sc;
  ClosedLoopOptions options;
  TeamData td;  // the measurements' workspace
  WorkerPool& pool;
  std::chrono::steady_clock::time_point wall0;
  std::unique_ptr<Plant> plant;
  RunResult res;
  Eigen::VectorXd x, x_meas;
  std::mt19937 noise_rng;
  std::normal_distribution<double> gauss{0.0, 1.0};
  std::vector<VecT<double>> u, u_applied;
  int steps = 0, sub = 0, j = 0;
  long log_every = 1;
  TrajectorySample sample;
  double held_since = -1.0;
  double t_now = 0.0;
  bool over = false;
  std::array<Interval, 2> intervals;
  Interval* previous = nullptr;
  std::vector<char> plant_passive, passive_before;
  std::optional<RobotData> progress_rd;  // reportProgress's workspace (agent 1)
  VecT<double> goal;                     // the object goal in effect (TeamController::goal)
};

void ClosedLoop::Impl::record(const Eigen::VectorXd& xs, double ts,
                              const std::vector<VecT<double>>& us,
                              const std::optional<WeldViolation>& w, bool log,
                              const JointInputContext& ctx, const VecT<double>* x_des) {
  const TeamModel& team = sc.team();
  ExactBelow exact;  // logged samples are exact; the others only where the run's minima can move
  if (!log) {
    exact.obstacle_separation = res.min_obstacle_separation;
    exact.agent_separation = res.min_agent_separation;
    // never below the true bound 0: a breach is then always computed exactly
    exact.obstacle_clearance = std::max(res.min_obstacle_clearance_m, 0.0);
    exact.agent_clearance = std::max(res.min_inter_agent_clearance_m, 0.0);
  }
  measure(sc, td, xs, us, ts, sample, exact, &res.constraints, ctx, x_des);
  ++res.constraints.states_checked;
  if (w) {
    res.has_welds = true;
    sample.weld_position_m = w->position_m;
    sample.weld_angle_rad = w->angle_rad;
    res.max_weld_position_m = std::max(res.max_weld_position_m, w->position_m);
    res.max_weld_angle_rad = std::max(res.max_weld_angle_rad, w->angle_rad);
  }
  res.min_obstacle_separation = std::min(res.min_obstacle_separation, sample.obstacle_separation);
  res.min_agent_separation = std::min(res.min_agent_separation, sample.agent_separation);
  res.min_singularity_margin = std::min(res.min_singularity_margin, sample.singularity_margin);
  res.min_arm_speed_margin = std::min(res.min_arm_speed_margin, sample.arm_speed_margin);
  res.min_torque_margin = std::min(res.min_torque_margin, sample.torque_margin);
  res.min_torque_rate_margin = std::min(res.min_torque_rate_margin, sample.torque_rate_margin);
  res.max_obstacle_function = std::max(res.max_obstacle_function, sample.obstacle_function);
  res.max_grasp_inconsistency = std::max(res.max_grasp_inconsistency, sample.grasp_inconsistency);
  res.min_obstacle_clearance_m =
      std::min(res.min_obstacle_clearance_m, sample.obstacle_clearance_m);
  res.min_inter_agent_clearance_m =
      std::min(res.min_inter_agent_clearance_m, sample.agent_clearance_m);
  for (const VecT<double>& ui : us)
    res.max_abs_input = std::max(res.max_abs_input, ui.cwiseAbs().maxCoeff());
  const VecE<double>& e = sample.e[0];
  double pos = 0.0, ang = 0.0;
  for (int r = 0; r < team.m(); ++r) (team.object.taskRow(r) < 3 ? pos : ang) += e(r) * e(r);
  const bool at_goal =
      std::sqrt(pos) < sc.converged_position() && std::sqrt(ang) < sc.converged_orientation();
  if (at_goal && held_since < 0.0) held_since = ts;
  if (!at_goal) held_since = -1.0;
  if (log) res.samples.push_back(sample);
}

void ClosedLoop::Impl::measureInterval(const Interval& iv) {
  const TeamModel& team = sc.team();
  const int N = team.agents();
  {
    // closed-loop cost: the paper's stage cost along the run, at the sampling instants
    const VecE<double>& e = sample.e[0];  // the state at t_j, measured last
    res.closed_loop_tracking_cost += sc.dt() * e.dot(sc.settingsOf(0).Q.cwiseProduct(e));
    for (int i = 0; i < N; ++i) {
      const VecT<double>& ui = iv.u[static_cast<std::size_t>(i)];
      res.closed_loop_input_cost += sc.dt() * ui.dot(sc.settingsOf(i).R.cwiseProduct(ui));
    }
  }
  // the set U_i: the applied inputs and their change from the previous interval's (zero
  // before t = 0, as the plant starts), against the true bounds
  ++res.constraints.intervals_checked;
  for (int i = 0; i < N; ++i) {
    const auto ui = static_cast<std::size_t>(i);
    const AgentOcpSettings& st = sc.settingsOf(i);
    const VecT<double>& uv = iv.u[ui];
    for (int c = 0; c < team.m(); ++c) {
      if (c < st.u_max.size() && ConstraintReport::breached(std::abs(uv(c)), st.u_max(c), true))
        res.constraints.add(ConstraintKind::kInput, i + 1, 0, c, true, st.u_max(c), std::abs(uv(c)),
                            iv.t0);
      const double rate = std::abs(uv(c) - u_applied[ui](c)) / sc.dt();
      // a passive robot's torque is its drives' (no agent commands it): no rate bound, also
      // at its switch from and back to an agent's input
      const bool commanded = (ui >= iv.passive.size() || iv.passive[ui] == 0) &&
                             (ui >= iv.passive_before.size() || iv.passive_before[ui] == 0);
      if (commanded && std::isfinite(st.du_max) &&
          ConstraintReport::breached(rate, st.du_max, true))
        res.constraints.add(ConstraintKind::kInputRate, i + 1, 0, c, true, st.du_max, rate, iv.t0);
    }
  }
  // the joint inputs at every plant state of the interval, from the previous interval's inputs
  const JointInputContext ctx{&u_applied, &iv.passive, &iv.passive_before};
  for (int s = 0; s < iv.n; ++s) {
    const auto us = static_cast<std::size_t>(s);
    record(iv.x[us], iv.t[us], iv.u, iv.weld[us], iv.log[us] != 0, ctx, &iv.goal);
  }
  u_applied = iv.u;
}

void ClosedLoop::Impl::reset(RunResult init) {
  waitAll();
  for (Interval& iv : intervals) iv.error = nullptr;
  res = std::move(init);
  if (options.measure_cost_unit) assignCostUnit(sc, res);
  wall0 = std::chrono::steady_clock::now();
  const TeamModel& team = sc.team();
  const int N = team.agents();
  plant = options.make_plant ? options.make_plant(sc) : makeRk4Plant(sc);
  plant->reset(teamState(team, sc.q0()));
  res.plant = plant->name();
  x = plant->state();
  // what the controllers measure: the state with zero-mean Gaussian noise on q and qd
  noise_rng.seed(sc.spec().plant.seed + 0x9e3779b9u);
  gauss.reset();
  x_meas = x;
  u.assign(static_cast<std::size_t>(N), VecT<double>::Zero(team.m()));
  steps = static_cast<int>(std::lround(sc.duration() / sc.dt()));
  sub = static_cast<int>(std::lround(sc.dt() / sc.plant_dt()));
  log_every = std::max(1L, std::lround(options.log_period / sc.plant_dt()));
  res.steps = steps;
  sample = TrajectorySample{};
  held_since = -1.0;
  goal = sc.x_des();
  record(x, 0.0, u, plant->weldViolation(), true);
  u_applied = u;  // the inputs of the previous interval (worker side)
  for (Interval& iv : intervals) {
    iv.x.assign(static_cast<std::size_t>(sub), x);
    iv.t.assign(static_cast<std::size_t>(sub), 0.0);
    iv.log.assign(static_cast<std::size_t>(sub), 0);
    iv.weld.assign(static_cast<std::size_t>(sub), std::nullopt);
    iv.task.set(&Interval::run, &iv);
    iv.body = [this, p = &iv] { measureInterval(*p); };
  }
  previous = nullptr;
  t_now = 0.0;
  j = 0;
  over = false;
  plant_passive.assign(static_cast<std::size_t>(N), 0);
  passive_before = plant_passive;
}

bool ClosedLoop::Impl::step(TeamController& controller) {
  if (over || j >= steps || res.plant_failed) {
    over = true;
    return false;
  }
  if (options.stop && options.stop()) {
    res.interrupted = true;
    res.steps = j;
    over = true;
    return false;
  }
  const TeamModel& team = sc.team();
  const int N = team.agents();
  const PlantSpec& ps = sc.spec().plant;
  t_now = j * sc.dt();
  x_meas = x;
  if (ps.noise_q > 0.0 || ps.noise_qd > 0.0)
    for (int i = 0; i < N; ++i) {
      const int n = team.robots[static_cast<std::size_t>(i)].nq();
      const int off = team.stateOffset(i);
      for (int k = 0; k < n; ++k) {
        x_meas(off + k) += ps.noise_q * gauss(noise_rng);
        x_meas(off + n + k) += ps.noise_qd * gauss(noise_rng);
      }
    }
  controller.computeInputs(j, t_now, x_meas, u, res);
  if (const VecT<double>* g = controller.goal()) goal = *g;
  const std::vector<char>* passive = controller.passive();
  if (passive != nullptr)
    for (int i = 0; i < N && i < static_cast<int>(passive->size()); ++i) {
      const auto ui = static_cast<std::size_t>(i);
      if ((*passive)[ui] != plant_passive[ui]) {
        plant->setPassive(i, (*passive)[ui] != 0);
        plant_passive[ui] = (*passive)[ui];
      }
    }
  Interval& iv = intervals[static_cast<std::size_t>(j % 2)];
  finish(iv);  // (measured two intervals ago)
  iv.passive = plant_passive;
  iv.passive_before = passive_before;
  passive_before = plant_passive;
  iv.u = u;
  iv.goal = goal;
  iv.n = 0;
  iv.t0 = j * sc.dt();
  for (int s = 0; s < sub; ++s) {
    try {
      plant->step(u, sc.plant_dt());
      x = plant->state();
    } catch (const std::exception& e) {
      res.plant_failed = true;
      res.plant_error = e.what();
      break;
    }
    const auto us = static_cast<std::size_t>(s);
    t_now = j * sc.dt() + (s + 1) * sc.plant_dt();
    iv.x[us] = x;
    iv.t[us] = t_now;
    iv.log[us] = (static_cast<long>(j) * sub + s + 1) % log_every == 0 ? 1 : 0;
    iv.weld[us] = plant->weldViolation();
    ++iv.n;
  }
  if (previous != nullptr) finish(*previous);  // in order
  pool.submit(iv.task);
  previous = &iv;
  ++j;
  if (options.progress) options.progress(static_cast<double>(j) / steps);
  if (options.on_progress) reportProgress();
  return true;
}

void ClosedLoop::Impl::reportProgress() {
  const TeamModel& team = sc.team();
  const RobotModel& r = team.robots[0];
  if (!progress_rd) progress_rd.emplace(r);
  RobotData& rd = *progress_rd;
  forwardKinematics(r, rd, x.segment(team.stateOffset(0), r.nq()));
  const Eigen::Vector3d p_O = rd.p_E + rd.R_E * team.grasps[0].p_EO;
  const Eigen::Matrix3d R_O = rd.R_E * team.grasps[0].R_EO;
  const VecT<double> e =
      objectTaskError(team.object.task, objectCoordinates<double>(team.object, p_O, R_O), goal);
  RunProgress p;
  p.step = j;
  p.steps = steps;
  p.t = t_now;
  p.duration = steps * sc.dt();
  p.fraction = steps > 0 ? static_cast<double>(j) / steps : 1.0;
  double pos = 0.0, ang = 0.0;
  for (int c = 0; c < team.m(); ++c) (team.object.taskRow(c) < 3 ? pos : ang) += e(c) * e(c);
  p.position_error_m = std::sqrt(pos);
  p.orientation_error_rad = std::sqrt(ang);
  options.on_progress(p);
}

void ClosedLoop::Impl::finishAll() {
  for (Interval& iv : intervals) finish(iv);
  res.sim_time_s = t_now;
  res.converged = held_since >= 0.0 && !res.plant_failed && !res.interrupted;
  res.time_to_converge_s = res.converged ? held_since : -1.0;
  res.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
}

ClosedLoop::ClosedLoop(const Scenario& scenario, const ClosedLoopOptions& options, RunResult init)
    : impl_(std::make_unique<Impl>(scenario, options)) {
  impl_->reset(std::move(init));
}

ClosedLoop::~ClosedLoop() = default;
ClosedLoop::ClosedLoop(ClosedLoop&&) noexcept = default;
ClosedLoop& ClosedLoop::operator=(ClosedLoop&&) noexcept = default;

void ClosedLoop::reset(RunResult init) {
  impl_->reset(std::move(init));
}

namespace {

// a SampleController and its passive flags as a TeamController, by reference (no copy per step)
class FunctionRef final : public TeamController {
 public:
  FunctionRef(const SampleController& f, const std::vector<char>* passive)
      : f_(f), passive_(passive) {}
  RunResult initialResult() const override { return {}; }
  void computeInputs(int j, double t, const Eigen::VectorXd& x, std::vector<VecT<double>>& u,
                     RunResult& res) override {
    f_(j, t, x, u, res);
  }
  const std::vector<char>* passive() const override { return passive_; }

 private:
  const SampleController& f_;
  const std::vector<char>* passive_;
};

}  // namespace

bool ClosedLoop::step(const SampleController& controller, const std::vector<char>* passive) {
  FunctionRef f(controller, passive);
  return impl_->step(f);
}

bool ClosedLoop::step(TeamController& controller) {
  return impl_->step(controller);
}

bool ClosedLoop::done() const {
  const Impl& m = *impl_;
  return m.over || m.j >= m.steps || m.res.plant_failed;
}

int ClosedLoop::sample() const {
  return impl_->j;
}

double ClosedLoop::time() const {
  return impl_->t_now;
}

const Eigen::VectorXd& ClosedLoop::state() const {
  return impl_->x;
}

const RunResult& ClosedLoop::result() {
  impl_->finishAll();
  return impl_->res;
}

RunResult ClosedLoop::run(const SampleController& controller, const std::vector<char>* passive) {
  FunctionRef f(controller, passive);
  return run(f);
}

RunResult ClosedLoop::run(TeamController& controller) {
  while (impl_->step(controller)) {
  }
  impl_->finishAll();
  return std::move(impl_->res);
}

RunResult simulateClosedLoop(const Scenario& sc, const ClosedLoopOptions& options,
                             TeamController& controller) {
  ClosedLoop loop(sc, options, controller.initialResult());
  return loop.run(controller);
}

std::unique_ptr<Plant> makeRk4Plant(const Scenario& sc) {
  const PlantSpec& p = sc.spec().plant;
  if (p.type == "mujoco")
    throw std::invalid_argument(
        "plant.type mujoco: the MuJoCo plant lives in cotrans_mujoco (makeScenarioPlant)");
  if (p.joint_friction > 0.0)
    throw std::invalid_argument("plant.joint_friction: the rk4 plant has no joint friction");
  return std::make_unique<Rk4TeamPlant>(mismatchedTeam(sc.team(), p.mismatch), p.joint_damping);
}

RunResult simulateClosedLoop(const Scenario& sc, const ClosedLoopOptions& options,
                             const SampleController& controller, RunResult init,
                             const std::vector<char>* passive) {
  ClosedLoop loop(sc, options, std::move(init));
  return loop.run(controller, passive);
}

}  // namespace cotrans
