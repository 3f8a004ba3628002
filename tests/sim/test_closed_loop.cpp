#include "cotrans/sim/closed_loop.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <exception>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "cotrans/io/scenario_generator.hpp"
#include "cotrans/io/scenario_yaml.hpp"
#include "cotrans/model/constraints.hpp"
#include "cotrans/sim/team_controllers.hpp"

namespace cotrans {
namespace {

// the first second of the paper run: every solve usable, the inputs inside their bounds, the
// rigid grasp held by the plant, the leader's object moving towards the goal along x
TEST(ClosedLoop, PaperScenarioFirstSecondIsWellFormed) {
  Scenario sc = paperScenario();
  sc = sc.edited([&](ScenarioSpec& e) { e.duration = 1.0; });
  const RunResult r = runDecentralized(sc);
  ASSERT_FALSE(r.plant_failed) << r.plant_error;
  EXPECT_EQ(r.steps, 10);
  EXPECT_NEAR(r.sim_time_s, 1.0, 1e-9);
  ASSERT_EQ(r.agents.size(), 3u);
  for (const AgentRunStats& a : r.agents) {
    EXPECT_EQ(a.failures, 0);
    EXPECT_EQ(a.solve_ms.size(), 10u);
  }
  EXPECT_LE(r.max_abs_input, 8.5 + 1e-9);
  EXPECT_LT(r.max_grasp_inconsistency, 1e-9);
  EXPECT_GT(r.min_obstacle_separation, 0.0);
  EXPECT_GT(r.min_singularity_margin, 0.0);
  const TrajectorySample& last = r.samples.back();
  EXPECT_GT(last.x_O(0), r.samples.front().x_O(0) + 0.01);
  EXPECT_LT(last.e[0].head(4).norm(), r.samples.front().e[0].head(4).norm());
}

// Generated seed 20 without its obstacles: five agents, three along the north edge 0.6 m
// apart, the leader in front. The rear north follower (agent 2) avoids agent 3, of lower
// priority, next to it. Held where agent 3 is at t_j (the paper's rule), every node had to keep
// its clearance to that spot, and agent 2 fell behind the leader's plan by 0.66; carried with
// the object (carry_lower_priority_volumes, docs/controllers.md), it keeps up. Measured with the
// leader's follower input rows hard and without their rates (as generated before the soft rows):
// with the rate rows the leader's plan there is slow enough for agent 2 to keep up either way
// (residual 0.019 held at t_j).
TEST(ClosedLoop, LowerPriorityAgentsCarriedWithTheObjectDoNotHoldBackTheAgentBehind) {
  ScenarioSpec spec = generateScenario(20);
  spec.controller.bound_follower_input_rates = false;
  spec.controller.soft_follower_inputs = false;
  spec.obstacles.clear();
  spec.duration = 1.5;
  double residual[2] = {0.0, 0.0};
  for (const bool carry : {true, false}) {
    spec.controller.carry_lower_priority_volumes = carry;
    const RunResult r = runDecentralized(buildScenario(spec, "generated seed 20"));
    ASSERT_FALSE(r.plant_failed) << r.plant_error;
    ASSERT_EQ(r.agents.size(), 5u);
    residual[carry ? 0 : 1] = r.agents[1].max_tracking_residual;
  }
  EXPECT_LT(residual[0], 0.05);  // track_tolerance
  EXPECT_GT(residual[1], 0.3);
}

// The leader's rows of its followers' input rates (controller.bound_follower_input_rates): on
// generated seed 24 the leader's plan swerves round the obstacle at t = 1.1 s faster than its
// three followers' rate bounds let them follow (each at its bound in fy); without the rows the
// plant then broke their arm-speed bound, which their own plans held (1.012 against 1 at
// t = 1.2 s, GCC's Release build; a Clang build's run, whose rounding differs, held it there).
// With the rows every hard constraint holds.
TEST(ClosedLoop, FollowerInputRateRowsKeepTheLeadersPlanOneTheFollowersCanFollow) {
  ScenarioSpec spec = generateScenario(24);
  spec.duration = 2.0;
  spec.controller.bound_follower_input_rates = true;
  spec.controller.soft_follower_inputs = false;  // the rows hard (as generated: soft)
  ClosedLoopOptions o;
  o.solver = "sqp-rti";
  const RunResult r = runDecentralized(buildScenario(spec, "generated seed 24"), o);
  ASSERT_FALSE(r.plant_failed) << r.plant_error;
  ASSERT_EQ(r.agents.size(), 4u);
  EXPECT_TRUE(r.constraints.allHeld());
}

// TeamController::goal (a goal sent while the team runs, docs/transport.md): from the instant a
// controller gives a goal, the run's error is measured against it; the same goal as the
// scenario's changes no bit
TEST(ClosedLoop, ControllersGoalIsWhatTheRunIsMeasuredAgainst) {
  Scenario sc = paperScenario();
  sc = sc.edited([&](ScenarioSpec& e) { e.duration = 0.5; });
  ClosedLoopOptions o;
  o.solver = "sqp-rti";
  struct WithGoal final : TeamController {
    WithGoal(const Scenario& s, const ClosedLoopOptions& opts, VecT<double> g)
        : inner(s, opts), goal_(std::move(g)) {}
    RunResult initialResult() const override { return inner.initialResult(); }
    void computeInputs(int j, double t, const Eigen::VectorXd& x, std::vector<VecT<double>>& u,
                       RunResult& res) override {
      inner.computeInputs(j, t, x, u, res);
    }
    const VecT<double>* goal() const override { return &goal_; }
    DecentralizedTeamController inner;
    VecT<double> goal_;
  };
  DecentralizedTeamController plain(sc, o);
  const RunResult a = simulateClosedLoop(sc, o, plain);
  WithGoal same(sc, o, sc.x_des());
  const RunResult b = simulateClosedLoop(sc, o, same);
  // the goal 1 m nearer the start along x
  const VecT<double> moved = sc.x_des() - VecT<double>::Unit(sc.team().m(), 0);
  WithGoal other(sc, o, moved);
  const RunResult c = simulateClosedLoop(sc, o, other);
  ASSERT_EQ(a.samples.size(), c.samples.size());
  EXPECT_EQ(a.closed_loop_tracking_cost, b.closed_loop_tracking_cost);
  EXPECT_EQ(a.samples.back().e[0], b.samples.back().e[0]);
  // the same motion (the agents steer to the scenario's goal), measured against the nearer goal
  EXPECT_EQ(a.samples.back().x_O, c.samples.back().x_O);
  EXPECT_NEAR(c.samples.back().e[0](0) - a.samples.back().e[0](0), 1.0, 1e-12);
  EXPECT_EQ(c.samples.front().e[0], a.samples.front().e[0]) << "t = 0: the scenario's goal";
  EXPECT_LT(c.closed_loop_tracking_cost, a.closed_loop_tracking_cost);
}

// the controllers see the state with seeded noise: the same seed gives the same run, another
// seed another one, and no noise none of either
TEST(ClosedLoop, MeasurementNoiseIsReproduciblePerSeed) {
  auto run = [](double noise, std::uint32_t seed) {
    Scenario sc = paperScenario();
    sc = sc.edited([&](ScenarioSpec& e) { e.duration = 0.3; });
    sc = sc.edited([&](ScenarioSpec& e) { e.plant.noise_q = noise; });
    sc = sc.edited([&](ScenarioSpec& e) { e.plant.noise_qd = noise; });
    sc = sc.edited([&](ScenarioSpec& e) { e.plant.seed = seed; });
    ClosedLoopOptions o;
    o.solver = "sqp-rti";
    const RunResult r = runDecentralized(sc, o);
    EXPECT_FALSE(r.plant_failed) << r.plant_error;
    return r.samples.back().q;
  };
  const auto a = run(1e-3, 3), b = run(1e-3, 3), c = run(1e-3, 4), clean = run(0.0, 3);
  double same = 0.0, other = 0.0, none = 0.0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    same = std::max(same, (a[i] - b[i]).cwiseAbs().maxCoeff());
    other = std::max(other, (a[i] - c[i]).cwiseAbs().maxCoeff());
    none = std::max(none, (a[i] - clean[i]).cwiseAbs().maxCoeff());
  }
  EXPECT_EQ(same, 0.0);
  EXPECT_GT(other, 1e-6);
  EXPECT_GT(none, 1e-6);
}

// offset-free control on a plant 20% heavier than the model (our rk4 plant): after 3 s the
// object sags less than without it
TEST(ClosedLoop, DisturbanceEstimateReducesTheOffsetOfAHeavierPlant) {
  auto sag = [](double gain) {
    Scenario sc = paperScenario();
    sc = sc.edited([&](ScenarioSpec& e) { e.duration = 3.0; });
    sc = sc.edited(
        [&](ScenarioSpec& e) { e.object.goal = sc.spec().object.start; });  // hold the start pose
    sc = sc.edited([&](ScenarioSpec& e) { e.plant.mismatch.mass_scale = 1.2; });
    sc = sc.edited([&](ScenarioSpec& e) { e.plant.mismatch.inertia_scale = 1.2; });
    sc = sc.edited([&](ScenarioSpec& e) { e.controller.disturbance_gain = gain; });
    ClosedLoopOptions o;
    o.solver = "sqp-rti";
    const RunResult r = runDecentralized(sc, o);
    EXPECT_FALSE(r.plant_failed) << r.plant_error;
    return r.samples.back().e[0].head(3).norm();
  };
  const double off = sag(0.0), on = sag(0.5);
  EXPECT_GT(off, 0.02);  // the paper's scheme has no integral action
  EXPECT_LT(on, 0.3 * off);
  RecordProperty("sag_without_m", std::to_string(off));
  RecordProperty("sag_with_m", std::to_string(on));
}

// The plant's clearance screening: with every plant step logged, every pair is computed exactly
// at every step; with one step in ten logged, the unlogged steps compute only the pairs whose
// lower bounds could move a minimum. The run's minima must be the same numbers, and they must
// be the minima of the exactly logged samples.
TEST(ClosedLoop, ClearanceScreeningKeepsTheRunsExactMinima) {
  Scenario sc = paperScenario();
  sc = sc.edited([&](ScenarioSpec& e) { e.duration = 2.0; });
  ClosedLoopOptions every, screened;
  every.solver = screened.solver = "sqp-rti";
  sc = sc.edited([&](ScenarioSpec& e) { e.plant_dt = 1e-3; });  // 2000 plant steps
  every.log_period = 0.0;                                       // every plant step
  screened.log_period = 0.01;
  const RunResult a = runDecentralized(sc, every);
  const RunResult b = runDecentralized(sc, screened);
  ASSERT_FALSE(a.plant_failed || b.plant_failed);
  ASSERT_EQ(a.samples.size(), static_cast<std::size_t>(2.0 / sc.plant_dt() + 1.5));
  EXPECT_EQ(a.min_obstacle_separation, b.min_obstacle_separation);
  EXPECT_EQ(a.min_agent_separation, b.min_agent_separation);
  EXPECT_EQ(a.min_obstacle_clearance_m, b.min_obstacle_clearance_m);
  EXPECT_EQ(a.min_inter_agent_clearance_m, b.min_inter_agent_clearance_m);
  double sep = 1e9, asep = 1e9, clear = 1e9, aclear = 1e9;
  for (const TrajectorySample& s : a.samples) {
    sep = std::min(sep, s.obstacle_separation);
    asep = std::min(asep, s.agent_separation);
    clear = std::min(clear, s.obstacle_clearance_m);
    aclear = std::min(aclear, s.agent_clearance_m);
  }
  EXPECT_EQ(sep, a.min_obstacle_separation);
  EXPECT_EQ(asep, a.min_agent_separation);
  EXPECT_EQ(clear, a.min_obstacle_clearance_m);
  EXPECT_EQ(aclear, a.min_inter_agent_clearance_m);
  // the logged samples of the screened run are exact too
  for (std::size_t k = 0; k < b.samples.size(); ++k) {
    const TrajectorySample& sb = b.samples[k];
    const TrajectorySample& sa = a.samples[k * 10];
    ASSERT_NEAR(sa.t, sb.t, 1e-12);
    EXPECT_EQ(sa.obstacle_clearance_m, sb.obstacle_clearance_m);
    EXPECT_EQ(sa.agent_clearance_m, sb.agent_clearance_m);
  }
}

// The background work changes no number: with the agents' stage sensitivities prefetched and the
// plant's margins measured on a worker, the run is the run without prefetch, bit for bit, and
// the prefetch is in effect (its time is reported per solve).
TEST(ClosedLoop, PrefetchAndBackgroundMeasurementChangeNothing) {
  auto run = [](bool prefetch) {
    Scenario sc = paperScenario();
    sc = sc.edited([&](ScenarioSpec& e) { e.duration = 2.0; });
    sc = sc.withAgentSettingsEdited([&](int, AgentOcpSettings& a) { a.prefetch = prefetch; });
    ClosedLoopOptions o;
    o.solver = "sqp-rti";
    return runDecentralized(sc, o);
  };
  const RunResult on = run(true), off = run(false);
  ASSERT_FALSE(on.plant_failed || off.plant_failed);
  ASSERT_EQ(on.samples.size(), off.samples.size());
  for (std::size_t k = 0; k < on.samples.size(); ++k)
    for (std::size_t i = 0; i < on.samples[k].q.size(); ++i) {
      ASSERT_EQ(on.samples[k].q[i], off.samples[k].q[i]) << k;
      ASSERT_EQ(on.samples[k].qd[i], off.samples[k].qd[i]) << k;
      ASSERT_EQ(on.samples[k].u[i], off.samples[k].u[i]) << k;
    }
  EXPECT_EQ(on.closed_loop_tracking_cost, off.closed_loop_tracking_cost);
  EXPECT_EQ(on.closed_loop_input_cost, off.closed_loop_input_cost);
  EXPECT_EQ(on.min_obstacle_separation, off.min_obstacle_separation);
  EXPECT_EQ(on.min_arm_speed_margin, off.min_arm_speed_margin);
  EXPECT_EQ(on.time_to_converge_s, off.time_to_converge_s);
  for (std::size_t i = 0; i < on.agents.size(); ++i) {
    EXPECT_EQ(on.agents[i].iterations, off.agents[i].iterations);
    const std::vector<double>& p = on.agents[i].prefetch_ms;
    ASSERT_EQ(p.size(), on.agents[i].solve_ms.size());
    EXPECT_EQ(p.front(), 0.0);  // nothing to prefetch before the first solve
    EXPECT_GT(*std::min_element(p.begin() + 1, p.end()), 0.0) << i;
    for (double v : off.agents[i].prefetch_ms) EXPECT_EQ(v, 0.0);
  }
}

// min sigma over the agents' and the object's volumes and the scenario's obstacles at its start
double startObstacleSeparation(const Scenario& sc) {
  double mn = 1e9;
  const TeamModel& team = sc.team();
  for (int i = 0; i < team.agents(); ++i) {
    const auto ui = static_cast<std::size_t>(i);
    RobotData rd(team.robots[ui]);
    forwardKinematics(team.robots[ui], rd, sc.q0()[ui]);
    std::array<WorldEllipsoid<double>, kMaxVolumes> vols;
    const int nv = agentVolumes(team.robots[ui], rd, vols);
    std::vector<WorldEllipsoid<double>> bodies(vols.begin(), vols.begin() + nv);
    if (i == 0)
      bodies.push_back(objectVolume<double>(team.object, rd.p_E + rd.R_E * team.grasps[0].p_EO,
                                            rd.R_E * team.grasps[0].R_EO));
    for (const WorldEllipsoid<double>& b : bodies)
      for (const Ellipsoid& o : sc.obstacles())
        mn = std::min(mn, ellipsoidSeparation<double>(b, toWorld<double>(o)));
  }
  return mn;
}

// The paper team started with an obstacle just behind the object, clear of it (sigma = 0.07 >
// 0, the true constraint) but inside the controllers' clearance epsilon 0.1: the leader's start
// state is outside its tightened set, so every hard solve is infeasible (no input moves the team
// away by 0.1 s). Without recovery the leader has no plan and brakes sample after sample: the
// team never leaves. With recovery (opt-in) the leader applies its recovery solves, leaves
// the obstacle behind, back into the tightened set, and no agent brakes; every hard constraint
// holds on the plant.
TEST(ClosedLoop, StartOutsideTheTightenedSetRecoversInsteadOfBraking) {
  ScenarioSpec spec = paperScenario().spec();
  ASSERT_EQ(spec.obstacles.size(), 1u);
  // sigma = 0.07 at the start: 0.09 is still feasible (the team clears 0.1 by node 1); at 0.05
  // the recovery maneuvers drove the leader's arm 1.1% over its true speed limit on the plant
  // (docs/controllers.md)
  constexpr double kSigma0 = 0.07;
  // the obstacle behind the object's start (x_O = 0, moving to +x), at sigma = kSigma0
  double lo = -3.0, hi = -0.3;  // obstacle centre x: far (sigma > kSigma0) .. overlapping
  for (int it = 0; it < 60; ++it) {
    const double mid = 0.5 * (lo + hi);
    spec.obstacles[0].center.x() = mid;
    double sigma = -1.0;  // buildScenario rejects a start inside the obstacle
    try {
      sigma = startObstacleSeparation(buildScenario(spec, "test"));
    } catch (const std::exception&) {
    }
    (sigma > kSigma0 ? lo : hi) = mid;
  }
  spec.obstacles[0].center.x() = lo;
  spec.duration = 2.0;
  const Scenario sc = buildScenario(spec, "test");
  const double sigma0 = startObstacleSeparation(sc);
  ASSERT_NEAR(sigma0, kSigma0, 1e-6);
  ASSERT_GT(sc.settingsOf(0).clearance, sigma0);
  std::vector<RunResult> runs;
  for (const bool recovery : {false, true}) {
    const Scenario s =
        sc.withAgentSettingsEdited([&](int, AgentOcpSettings& st) { st.recovery = recovery; });
    runs.push_back(runDecentralized(s));
    const RunResult& r = runs.back();
    ASSERT_FALSE(r.plant_failed) << r.plant_error;
    for (const ConstraintViolation& v : r.constraints.violations)
      ADD_FAILURE() << (recovery ? "recovery: " : "off: ") << constraintName(v.kind) << " agent "
                    << v.agent << " index " << v.index << " worst " << v.worst << " bound "
                    << v.bound << " at " << v.worst_t << " s (" << v.count << " times)";
    RecordProperty(recovery ? "recovery_leader_recoveries" : "off_leader_brakes",
                   recovery ? r.agents[0].recoveries : r.agents[0].brakes);
  }
  const RunResult& off = runs[0];
  const RunResult& on = runs[1];
  EXPECT_GE(off.agents[0].brakes, 15);  // of 20 samples
  EXPECT_EQ(off.agents[0].recoveries, 0);
  EXPECT_LT(std::abs(off.samples.back().x_O(0) - off.samples.front().x_O(0)), 0.01);
  EXPECT_GE(on.agents[0].recoveries, 1);
  for (const AgentRunStats& a : on.agents) EXPECT_EQ(a.brakes, 0) << a.role;
  EXPECT_GT(on.samples.back().x_O(0), on.samples.front().x_O(0) + 0.05);
  EXPECT_GT(on.samples.back().obstacle_separation, sc.settingsOf(0).clearance - 1e-3);
  // once back inside the set the hard solves are usable again: the recoveries stop
  EXPECT_EQ(on.agents[0].source.back(), InputSource::kSolve);
}

TEST(ClosedLoop, StopRequestEndsTheRunAtASamplingInstant) {
  Scenario sc = paperScenario();
  sc = sc.edited([&](ScenarioSpec& e) { e.duration = 1.0; });
  ClosedLoopOptions opt;
  opt.solver = "sqp-rti";
  int asked = 0;
  opt.stop = [&asked] { return ++asked > 2; };  // stop before the third instant
  const RunResult r = runDecentralized(sc, opt);
  EXPECT_TRUE(r.interrupted);
  EXPECT_FALSE(r.converged);
  EXPECT_EQ(r.steps, 2);
  EXPECT_NEAR(r.sim_time_s, 2 * sc.dt(), 1e-12);
  EXPECT_EQ(r.agents[0].solve_ms.size(), 2u);
  ASSERT_FALSE(r.samples.empty());
  EXPECT_LE(r.samples.back().t, 2 * sc.dt() + 1e-12);
}

// The stall as the team approaches the obstacle at 1.2 m/s (t = 1.0-1.3 s). The leader's last
// plan (horizon 0.5 s) ends heading for the obstacle; followed to its end, the stop began too
// late and the object entered the obstacle (clearance -0.067 m with the stall at 1.0 s, before
// BrakeCheck). The plant now refuses such a plan and stops the team at once, or follows the
// plan while stopping at once would breach sooner: every hard constraint holds.
TEST(ClosedLoop, StalledLeaderNearTheObstacleIsStoppedWhileItCanBe) {
  for (const double at : {1.0, 1.1, 1.2, 1.3}) {
    Scenario sc = paperScenario();
    sc = sc.edited([&](ScenarioSpec& e) { e.duration = 4.0; });
    ClosedLoopOptions opt;
    opt.solver = "sqp-rti";
    opt.stall.agent = 0;
    opt.stall.at_s = at;
    opt.stall.for_s = 1.0;
    const RunResult r = runDecentralized(sc, opt);
    ASSERT_FALSE(r.plant_failed) << r.plant_error;
    EXPECT_TRUE(r.constraints.allHeld()) << "stall at " << at << " s";
    EXPECT_GT(r.min_obstacle_clearance_m, 0.0) << at;
    if (at == 1.0) {
      EXPECT_GE(r.transport.kept_plans_refused, 1);
    }
  }
}

// the stall fault (issue 16): the leader's inputs do not reach the plant during [2 s, 3 s).
// The plant applies the leader's last plan (made at t = 1.9 s) shifted while it lasts, then
// stops the robot with its own FHOCP (the brake only if that solve failed); the followers read
// the leader's prediction shifted, then hold; the leader resumes at t = 3 s, and every hard
// constraint holds throughout.
TEST(ClosedLoop, StalledLeaderRunsOnItsKeptPlanThenStopsAndTheTeamResumes) {
  Scenario sc = paperScenario();
  sc = sc.edited([&](ScenarioSpec& e) { e.duration = 4.0; });
  ClosedLoopOptions opt;
  opt.solver = "sqp-rti";
  opt.stall.agent = 0;
  opt.stall.at_s = 2.0;
  opt.stall.for_s = 1.0;
  const RunResult r = runDecentralized(sc, opt);
  ASSERT_FALSE(r.plant_failed) << r.plant_error;
  EXPECT_TRUE(r.constraints.allHeld());
  const TransportStats& ts = r.transport;
  EXPECT_EQ(ts.stalled_instants, 10);
  EXPECT_EQ(ts.input_deadlines_missed, 10);
  EXPECT_EQ(ts.plan_keeper_inputs + ts.plant_stops + ts.plant_brakes, 10);
  EXPECT_EQ(ts.plant_brakes, 0) << "every stop solve usable";
  const int horizon = sc.settingsOf(0).horizon;
  EXPECT_EQ(ts.plan_keeper_inputs, horizon - 1) << "u_1..u_{N-1} of the plan made at 1.9 s";
  const std::vector<InputSource>& f = r.agents[0].source;
  ASSERT_EQ(f.size(), 40u);
  for (int j = 0; j < 40; ++j) {
    const auto uj = static_cast<std::size_t>(j);
    if (j < 20 || j >= 30)
      EXPECT_TRUE(fromAgent(f[uj])) << j;
    else if (j < 20 + horizon - 1)
      EXPECT_EQ(f[uj], InputSource::kPlanKeeper) << j;
    else
      EXPECT_EQ(f[uj], InputSource::kPlantStop) << j;
  }
  // the followers held once the leader's prediction was older than max_prediction_age
  EXPECT_GT(ts.agent_holds, 0);
  EXPECT_GT(ts.stale_predictions, 0);
  EXPECT_GT(ts.missing_predictions, 0);
  for (std::size_t i = 1; i < 3; ++i) {
    EXPECT_EQ(r.agents[i].source[21], InputSource::kSolve) << "age 2: read shifted";
    EXPECT_EQ(r.agents[i].source[25], InputSource::kHold) << "age 6: the team holds";
    EXPECT_EQ(r.agents[i].source[39], InputSource::kSolve) << "resumed";
  }
  // the same run without the stall is another run, and both start alike
  Scenario sc2 = sc;
  ClosedLoopOptions plain;
  plain.solver = "sqp-rti";
  const RunResult p = runDecentralized(sc2, plain);
  EXPECT_EQ(p.transport.plan_keeper_inputs, 0);
  EXPECT_EQ(p.transport.agent_holds, 0);
  EXPECT_EQ(p.samples[100].x_O, r.samples[100].x_O) << "identical before the stall (t = 1 s)";
  EXPECT_NE(p.samples.back().x_O, r.samples.back().x_O);
  // after the stall the error goes down again
  const auto error = [&](double t) {
    const auto k = static_cast<std::size_t>(std::lround(t / opt.log_period));
    return r.samples[k].e[0].head(2).norm();
  };
  EXPECT_LT(error(4.0), error(3.2));
}

TEST(ClosedLoop, SlowedStallIsRefusedInProcessAndTheCentralizedControllerHasNoStall) {
  Scenario sc = paperScenario();
  sc = sc.edited([&](ScenarioSpec& e) { e.duration = 0.2; });
  ClosedLoopOptions opt;
  opt.stall.agent = 1;
  opt.stall.for_s = 1.0;
  opt.stall.factor = 2.0;  // slowed solves: a paced DDS run only
  EXPECT_THROW(runDecentralized(sc, opt), std::invalid_argument);
  opt.stall.factor = 1.0;
  opt.stall.agent = 3;  // the paper team has agents 0..2
  EXPECT_THROW(runDecentralized(sc, opt), std::invalid_argument);
  opt.stall.agent = 0;
  EXPECT_THROW(runCentralized(sc, opt), std::invalid_argument);
}

// Leader failover (issue 16; docs/controllers.md, "Leader failover"): the leader is killed at
// t = 5 s of simulated time. Its robot runs on its kept plan for that instant, then agent 2
// takes the leader's FHOCP over with the renormalized shares, carrying the dead robot (passive:
// its drives hold its own weight) as a load; the team converges with every hard constraint held.
RunResult killedLeaderRun(const Scenario& sc, double restart_at = -1.0) {
  ClosedLoopOptions opt;
  opt.solver = "sqp-rti";
  opt.kill.agent = 0;
  opt.kill.at_s = 5.0;
  if (restart_at > 0.0) opt.kill.restart_at_s = restart_at;
  return runDecentralized(sc, opt);
}

void expectFailoverAt51(const RunResult& r, int agents) {
  ASSERT_FALSE(r.plant_failed) << r.plant_error;
  const TransportStats& ts = r.transport;
  EXPECT_EQ(ts.agent_kills, 1);
  EXPECT_EQ(ts.failovers, 1);
  ASSERT_EQ(ts.failover_times_s.size(), 1u);
  EXPECT_NEAR(ts.failover_times_s[0], 5.1, 1e-9);
  EXPECT_FALSE(ts.safe_stop);
  ASSERT_GE(ts.configurations.size(), 2u);
  std::string live = "epoch 1: 2";
  for (int i = 3; i <= agents; ++i) live += ">" + std::to_string(i);
  EXPECT_EQ(ts.configurations[1].second, live + ", passive 1");
  const AgentRunStats& dead = r.agents[0];
  ASSERT_EQ(dead.status.size(), 600u);
  EXPECT_EQ(dead.source[50], InputSource::kPlanKeeper)
      << "its kept plan at the instant of its death";
  EXPECT_EQ(dead.source[51], InputSource::kPassive);
  EXPECT_STREQ(dead.statusName(51), "passive");
  EXPECT_EQ(ts.input_deadlines_missed, 1);
}

TEST(ClosedLoop, KilledLeaderFailsOverAndThePaperTeamConvergesWithEveryConstraintHeld) {
  const Scenario sc = paperScenario();
  const RunResult r = killedLeaderRun(sc);
  expectFailoverAt51(r, 3);
  EXPECT_EQ(r.transport.epoch, 1);
  EXPECT_EQ(r.transport.passive_instants, 549);
  EXPECT_TRUE(r.constraints.allHeld());
  EXPECT_TRUE(r.converged);
  EXPECT_LT(r.time_to_converge_s, 25.0);  // 16.4 s (13.2 s without the kill)
  EXPECT_GT(r.min_singularity_margin, 0.0);
  EXPECT_GT(r.min_arm_speed_margin, 0.0);
  EXPECT_GT(r.min_obstacle_clearance_m, 0.0);
  // the new leader and its follower solve every instant after the takeover
  for (std::size_t i = 1; i < 3; ++i) {
    EXPECT_EQ(r.agents[i].status.size(), 600u);
    EXPECT_EQ(r.agents[i].brakes, 0);
  }
  // the same run without the kill: identical up to the kill
  ClosedLoopOptions plain;
  plain.solver = "sqp-rti";
  Scenario short_sc = sc;
  short_sc = short_sc.edited([&](ScenarioSpec& e) { e.duration = 5.0; });
  const RunResult p = runDecentralized(short_sc, plain);
  EXPECT_EQ(p.samples[499].x_O, r.samples[499].x_O) << "identical before the kill";
}

TEST(ClosedLoop, KilledLeaderOfFourAgentsFailsOverAndTheTeamConvergesWithEveryConstraintHeld) {
  const Scenario sc =
      loadScenarioFile(std::string(COTRANS_SOURCE_DIR) + "/scenarios/four_agents.yaml");
  const RunResult r = killedLeaderRun(sc);
  expectFailoverAt51(r, 4);
  EXPECT_TRUE(r.constraints.allHeld());
  EXPECT_TRUE(r.converged);
}

// the killed leader restarts at 15 s and rejoins as the lowest-priority follower (epoch 2): its
// share comes back, its robot is driven by it again, and the team converges with every
// constraint held; agent 2 stays the leader
TEST(ClosedLoop, RestartedLeaderRejoinsAsTheLowestPriorityFollower) {
  const RunResult r = killedLeaderRun(paperScenario(), 15.0);
  expectFailoverAt51(r, 3);
  const TransportStats& ts = r.transport;
  EXPECT_EQ(ts.rejoins, 1);
  EXPECT_EQ(ts.agent_restarts, 1);
  ASSERT_EQ(ts.rejoin_times_s.size(), 1u);
  EXPECT_NEAR(ts.rejoin_times_s[0], 15.0, 1e-9);
  EXPECT_EQ(ts.epoch, 2);
  ASSERT_EQ(ts.configurations.size(), 3u);
  EXPECT_EQ(ts.configurations[2].second, "epoch 2: 2>3>1");
  EXPECT_EQ(ts.passive_instants, 150 - 51);
  EXPECT_EQ(r.agents[0].source[149], InputSource::kPassive);
  EXPECT_TRUE(fromAgent(r.agents[0].source[150]));
  EXPECT_TRUE(r.agents[0].status[150].has_value());
  EXPECT_TRUE(r.constraints.allHeld());
  EXPECT_TRUE(r.converged);
}

// the live agents cannot carry the load within the carry margin (here 50% of u_max: agent 2
// would need 76% to hold its renormalized share): no failover, the team comes to a safe stop
// (every live agent holds, the dead robot on the plant's fallback) with every constraint held
TEST(ClosedLoop, TeamThatCannotCarryTheDeadRobotComesToASafeStop) {
  Scenario sc = paperScenario();
  sc = sc.edited([&](ScenarioSpec& e) { e.duration = 12.0; });
  ClosedLoopOptions opt;
  opt.solver = "sqp-rti";
  opt.kill.agent = 0;
  opt.kill.at_s = 5.0;
  opt.carry_margin = 0.5;
  const RunResult r = runDecentralized(sc, opt);
  ASSERT_FALSE(r.plant_failed) << r.plant_error;
  const TransportStats& ts = r.transport;
  EXPECT_TRUE(ts.safe_stop);
  EXPECT_NEAR(ts.safe_stop_time_s, 5.1, 1e-9);
  EXPECT_NE(ts.safe_stop_reason.find("agent 2"), std::string::npos) << ts.safe_stop_reason;
  EXPECT_EQ(ts.failovers, 0);
  EXPECT_EQ(ts.epoch, 0);
  EXPECT_EQ(ts.passive_instants, 0);
  EXPECT_GT(ts.agent_holds, 0);
  EXPECT_EQ(r.agents[1].source.back(), InputSource::kHold);
  EXPECT_TRUE(r.constraints.allHeld());
  // at rest at the end
  EXPECT_LT(r.samples.back().v_O.norm(), 0.05);
}

TEST(ClosedLoop, KillFaultIsValidated) {
  Scenario sc = paperScenario();
  sc = sc.edited([&](ScenarioSpec& e) { e.duration = 0.2; });
  ClosedLoopOptions opt;
  opt.kill.agent = 3;  // the paper team has agents 0..2
  EXPECT_THROW(runDecentralized(sc, opt), std::invalid_argument);
  opt.kill.agent = 0;
  opt.kill.at_s = 1.0;
  opt.kill.restart_at_s = 0.5;  // before the kill
  EXPECT_THROW(runDecentralized(sc, opt), std::invalid_argument);
  opt.kill.restart_at_s = 2.0;
  opt.stall.agent = 1;
  opt.stall.for_s = 1.0;
  EXPECT_THROW(runDecentralized(sc, opt), std::invalid_argument);
}

}  // namespace
}  // namespace cotrans

namespace cotrans {
namespace {

// the controllers behind runDecentralized and runCentralized as objects: a ClosedLoop stepped
// under each (from the user's loop) gives the library's run bit for bit, the kill fault's
// passive flags included; a function is a controller too
TEST(ClosedLoop, TeamControllersSteppedByHandGiveTheLibrarysRuns) {
  const Scenario sc = paperScenario().edited([](ScenarioSpec& e) { e.duration = 1.5; });
  ClosedLoopOptions o;
  o.solver = "sqp-rti";
  ClosedLoopOptions killed = o;
  killed.kill.agent = 0;  // the leader dies at 0.5 s: agent 2 takes over, agent 1 passive
  killed.kill.at_s = 0.5;
  for (const ClosedLoopOptions* opt : {&o, &killed}) {
    const RunResult library = runDecentralized(sc, *opt);
    DecentralizedTeamController team(sc, *opt);
    EXPECT_EQ(team.passive() != nullptr, opt == &killed);
    EXPECT_EQ(team.initialResult().controller, "decentralized");
    EXPECT_EQ(team.initialResult().agents.at(1).role, "follower");
    ClosedLoop loop(sc, *opt, team.initialResult());
    int steps = 0;
    while (loop.step(team)) ++steps;
    EXPECT_EQ(steps, 15);
    const RunResult& mine = loop.result();
    ASSERT_EQ(mine.samples.size(), library.samples.size());
    for (std::size_t k = 0; k < mine.samples.size(); ++k) {
      ASSERT_EQ(mine.samples[k].q, library.samples[k].q) << k;
      ASSERT_EQ(mine.samples[k].u, library.samples[k].u) << k;
    }
    EXPECT_EQ(mine.transport.failovers, library.transport.failovers);
    EXPECT_EQ(mine.transport.passive_instants, library.transport.passive_instants);
    EXPECT_EQ(mine.agents.at(0).source, library.agents.at(0).source);
  }
  EXPECT_EQ(runDecentralized(sc, killed).transport.failovers, 1);
  EXPECT_GT(runDecentralized(sc, killed).transport.passive_instants, 0);

  ClosedLoopOptions central;
  central.solver = "sqp";
  const Scenario shorter = sc.edited([](ScenarioSpec& e) { e.duration = 0.5; });
  const std::unique_ptr<TeamController> c =
      makeTeamController(shorter, ControllerKind::kCentralized, central);
  EXPECT_EQ(c->initialResult().controller, "centralized");
  EXPECT_EQ(c->passive(), nullptr);
  const RunResult stepped = simulateClosedLoop(shorter, central, *c);
  const RunResult whole = runCentralized(shorter, central);
  ASSERT_EQ(stepped.samples.size(), whole.samples.size());
  for (std::size_t k = 0; k < whole.samples.size(); ++k)
    ASSERT_EQ(stepped.samples[k].q, whole.samples[k].q) << k;
  ClosedLoopOptions stalled = central;  // the stall fault is the decentralized agents' only
  stalled.stall.agent = 1;
  stalled.stall.at_s = 0.1;
  stalled.stall.for_s = 0.1;
  EXPECT_THROW(CentralizedTeamController(shorter, stalled), std::invalid_argument);

  // a function with its own passive flags: robot 2 passive from the start
  std::vector<char> flags{0, 1, 0};
  int calls = 0;
  FunctionTeamController f(
      [&calls](int, double, const Eigen::VectorXd&, std::vector<VecT<double>>& u, RunResult&) {
        ++calls;
        for (VecT<double>& ui : u) ui.setZero();
      },
      [] {
        RunResult r;
        r.controller = "mine";
        r.agents.resize(3);
        return r;
      }(),
      &flags);
  const RunResult fr = simulateClosedLoop(shorter, ClosedLoopOptions{}, f);
  EXPECT_EQ(calls, 5);
  EXPECT_EQ(fr.controller, "mine");
  EXPECT_EQ(f.passive(), &flags);
}

// Problem 1's joint input bounds on the plant: an input whose torque J^T u breaks the bound is
// recorded (torque, and torque_rate at its jump from zero), a passive robot's is not; and the
// decentralized controller of scenarios/paper_torque.yaml keeps both bounds at every plant step
TEST(ClosedLoop, TorqueBoundsHoldAndBindOnThePlant) {
  const Scenario tight = paperScenario().edited([](ScenarioSpec& e) {
    e.duration = 0.3;
    e.agents[0].tau_max = Eigen::VectorXd::Constant(1, 1.0);
    e.agents[0].dtau_max = Eigen::VectorXd::Constant(1, 10.0);
  });
  auto push = [](int, double, const Eigen::VectorXd&, std::vector<VecT<double>>& u, RunResult&) {
    for (VecT<double>& ui : u) {
      ui.setZero();
      ui(2) = 5.0;  // up: the arm joints' torques J^T u are well above 1
    }
  };
  RunResult init;
  init.agents.resize(3);
  const RunResult r = simulateClosedLoop(tight, ClosedLoopOptions{}, push, init);
  bool torque = false, rate = false;
  for (const ConstraintViolation& v : r.constraints.violations) {
    if (v.kind == ConstraintKind::kTorque) {
      torque = true;
      EXPECT_EQ(v.agent, 1);
      EXPECT_EQ(v.bound, 1.0);
      EXPECT_GT(v.worst, 1.0);
    }
    if (v.kind == ConstraintKind::kTorqueRate) {
      rate = true;
      EXPECT_EQ(v.agent, 1);
      EXPECT_NEAR(v.first_t, tight.plant_dt(), 1e-12);  // the jump at t = 0
    }
  }
  EXPECT_TRUE(torque);
  EXPECT_TRUE(rate);
  EXPECT_LT(r.min_torque_margin, 0.0);
  EXPECT_LT(r.min_torque_rate_margin, 0.0);
  // robot 1 passive: its torque is its drives', not an agent's input
  std::vector<char> passive{1, 0, 0};
  FunctionTeamController pc(push, init, &passive);
  const RunResult rp = simulateClosedLoop(tight, ClosedLoopOptions{}, pc);
  for (const ConstraintViolation& v : rp.constraints.violations)
    EXPECT_TRUE(v.kind != ConstraintKind::kTorque && v.kind != ConstraintKind::kTorqueRate);
  EXPECT_EQ(rp.min_torque_margin, 1e9);

  const Scenario sc = loadScenarioFile(COTRANS_SOURCE_DIR "/scenarios/paper_torque.yaml")
                          .edited([](ScenarioSpec& e) { e.duration = 3.0; });
  ClosedLoopOptions opt;
  opt.solver = "sqp-rti";
  const RunResult run = runDecentralized(sc, opt);
  EXPECT_TRUE(run.constraints.allHeld());
  EXPECT_GE(run.min_torque_margin, 0.0);
  EXPECT_LT(run.min_torque_margin, 8.8);  // measured: the bound is there
  EXPECT_GE(run.min_torque_rate_margin, 0.0);
}

// the loop as an object: stepped by hand it gives the run simulateClosedLoop gives, result()
// may be read midway (and the run goes on), a stop ends it, reset() starts it again from t = 0
TEST(ClosedLoop, SteppedLoopEqualsTheWholeRunAndResets) {
  const Scenario sc = paperScenario().edited([](ScenarioSpec& e) { e.duration = 0.5; });
  // gravity compensation plus a push along x that the controller changes every instant
  auto controller = [](int j, double, const Eigen::VectorXd&, std::vector<VecT<double>>& u,
                       RunResult&) {
    for (VecT<double>& ui : u) {
      ui.setZero();
      ui(0) = 0.5 * (j % 3);
    }
  };
  RunResult init;
  init.agents.resize(3);
  const RunResult whole = simulateClosedLoop(sc, ClosedLoopOptions{}, controller, init);
  ClosedLoop loop(sc, ClosedLoopOptions{}, init);
  EXPECT_EQ(loop.sample(), 0);
  EXPECT_FALSE(loop.done());
  ASSERT_TRUE(loop.step(controller));
  ASSERT_TRUE(loop.step(controller));
  EXPECT_EQ(loop.sample(), 2);
  EXPECT_NEAR(loop.time(), 0.2, 1e-12);
  const RunResult& midway = loop.result();
  EXPECT_EQ(midway.constraints.intervals_checked, 2);
  EXPECT_EQ(midway.constraints.states_checked, 2 * 10 + 1);
  int steps = 2;
  while (loop.step(controller)) ++steps;
  EXPECT_EQ(steps, 5);
  EXPECT_TRUE(loop.done());
  EXPECT_FALSE(loop.step(controller));
  const RunResult& stepped = loop.result();
  ASSERT_EQ(stepped.samples.size(), whole.samples.size());
  for (std::size_t k = 0; k < whole.samples.size(); ++k) {
    EXPECT_EQ(stepped.samples[k].q, whole.samples[k].q) << k;
    EXPECT_EQ(stepped.samples[k].qd, whole.samples[k].qd) << k;
  }
  EXPECT_EQ(stepped.constraints.states_checked, whole.constraints.states_checked);
  EXPECT_EQ(stepped.constraints.violations.size(), whole.constraints.violations.size());
  EXPECT_EQ(stepped.min_obstacle_clearance_m, whole.min_obstacle_clearance_m);
  EXPECT_EQ(stepped.closed_loop_input_cost, whole.closed_loop_input_cost);
  // again from the start, stopped after one instant
  loop.reset(init);
  EXPECT_EQ(loop.sample(), 0);
  EXPECT_EQ(loop.time(), 0.0);
  ASSERT_TRUE(loop.step(controller));
  EXPECT_EQ(loop.result().samples[10].q, whole.samples[10].q);
  ClosedLoopOptions stop_now;
  int asked = 0;
  stop_now.stop = [&asked] { return ++asked > 1; };
  ClosedLoop stopped(sc, stop_now, init);
  EXPECT_TRUE(stopped.step(controller));
  EXPECT_FALSE(stopped.step(controller));
  EXPECT_TRUE(stopped.result().interrupted);
  EXPECT_FALSE(stopped.result().converged);
  EXPECT_EQ(stopped.result().steps, 1);
}

}  // namespace
}  // namespace cotrans

namespace cotrans {
namespace {

int threadsOfThisProcess() {
  int n = 0;
  for ([[maybe_unused]] const auto& e : std::filesystem::directory_iterator("/proc/self/task")) ++n;
  return n;
}

// the worker pool is the caller's: a pool without workers runs the whole team on the calling
// thread (no thread is started during the run), and any pool gives the same run
TEST(ClosedLoop, OwnWorkerPoolGivesTheSameRunAndNoHiddenThreads) {
  const Scenario sc = paperScenario().edited([](ScenarioSpec& e) { e.duration = 1.0; });
  // first, before anything starts the shared pool (CTest runs each test in a process of its own)
  ClosedLoopOptions o;
  o.solver = "sqp-rti";
  WorkerPool none(0);
  const int before = threadsOfThisProcess();
  int most = 0;
  o.pool = &none;
  o.progress = [&most](double) { most = std::max(most, threadsOfThisProcess()); };
  const RunResult inline_run = runDecentralized(sc, o);
  EXPECT_EQ(most, before) << "threads started during a run on a pool without workers";
  o.progress = nullptr;
  WorkerPool one(1);
  o.pool = &one;
  const RunResult own = runDecentralized(sc, o);
  o.pool = nullptr;
  const RunResult shared = runDecentralized(sc, o);
  ASSERT_EQ(inline_run.samples.size(), shared.samples.size());
  ASSERT_EQ(own.samples.size(), shared.samples.size());
  for (std::size_t k = 0; k < shared.samples.size(); ++k) {
    EXPECT_EQ(inline_run.samples[k].q, shared.samples[k].q) << k;
    EXPECT_EQ(own.samples[k].q, shared.samples[k].q) << k;
  }
  EXPECT_TRUE(inline_run.constraints.allHeld());
}

// on_progress: after every sampling instant, the time reached and the object's error there
// (agent 1's e, split into position and orientation rows), the same as the logged sample at
// that time; a run told of its progress is the same run
TEST(ClosedLoop, OnProgressReportsTheTimeAndTheObjectErrorWithoutChangingTheRun) {
  const Scenario sc = paperScenario().edited([](ScenarioSpec& e) { e.duration = 1.0; });
  ClosedLoopOptions o;
  o.solver = "sqp-rti";
  std::vector<RunProgress> seen;
  o.on_progress = [&seen](const RunProgress& p) { seen.push_back(p); };
  const RunResult told = runDecentralized(sc, o);
  o.on_progress = nullptr;
  const RunResult plain = runDecentralized(sc, o);
  ASSERT_EQ(seen.size(), 10u);
  const TeamModel& team = sc.team();
  for (std::size_t k = 0; k < seen.size(); ++k) {
    const RunProgress& p = seen[k];
    EXPECT_EQ(p.step, static_cast<int>(k) + 1);
    EXPECT_EQ(p.steps, 10);
    EXPECT_NEAR(p.duration, 1.0, 1e-12);
    EXPECT_NEAR(p.t, 0.1 * static_cast<double>(k + 1), 1e-9);
    EXPECT_NEAR(p.fraction, 0.1 * static_cast<double>(k + 1), 1e-12);
    // the logged sample at p.t (every plant step is logged: log_period = plant_dt)
    const auto it =
        std::find_if(told.samples.begin(), told.samples.end(),
                     [&](const TrajectorySample& s) { return std::abs(s.t - p.t) < 1e-9; });
    ASSERT_NE(it, told.samples.end()) << p.t;
    double pos = 0.0, ang = 0.0;
    for (int c = 0; c < team.m(); ++c)
      (team.object.taskRow(c) < 3 ? pos : ang) += it->e[0](c) * it->e[0](c);
    EXPECT_NEAR(p.position_error_m, std::sqrt(pos), 1e-12) << p.t;
    EXPECT_NEAR(p.orientation_error_rad, std::sqrt(ang), 1e-12) << p.t;
  }
  EXPECT_GT(seen.front().position_error_m, seen.back().position_error_m);  // towards the goal
  EXPECT_GT(seen.back().orientation_error_rad, 0.0);
  ASSERT_EQ(told.samples.size(), plain.samples.size());
  for (std::size_t k = 0; k < plain.samples.size(); ++k)
    EXPECT_EQ(told.samples[k].q, plain.samples[k].q) << k;
}

}  // namespace
}  // namespace cotrans
