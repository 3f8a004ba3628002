#include "../scenario_access.hpp"
#include "cotrans/sim/constraint_monitor.hpp"

#include <cmath>
#include <limits>

#include <gtest/gtest.h>

#include "cotrans/io/scenario_yaml.hpp"
#include "cotrans/sim/closed_loop.hpp"

namespace cotrans {
namespace {

TEST(ConstraintReport, BreachIsBeyondTheRelativeTolerance) {
  const double tol = ConstraintReport::kTolerance;
  EXPECT_FALSE(ConstraintReport::breached(1.0, 1.0, true));
  EXPECT_FALSE(ConstraintReport::breached(1.0 + 0.5 * tol, 1.0, true));
  EXPECT_TRUE(ConstraintReport::breached(1.0 + 2 * tol, 1.0, true));
  EXPECT_FALSE(ConstraintReport::breached(-0.5 * tol, 0.0, false));
  EXPECT_TRUE(ConstraintReport::breached(-2 * tol, 0.0, false));
  // relative above |bound| = 1
  EXPECT_FALSE(ConstraintReport::breached(100.0 + 50 * tol, 100.0, true));
  EXPECT_TRUE(ConstraintReport::breached(100.0 + 200 * tol, 100.0, true));
  // a non-finite value is never inside its bound
  EXPECT_TRUE(ConstraintReport::breached(std::numeric_limits<double>::quiet_NaN(), 1.0, true));
  EXPECT_TRUE(ConstraintReport::breached(std::numeric_limits<double>::infinity(), 1.0, true));
  EXPECT_TRUE(ConstraintReport::breached(-std::numeric_limits<double>::infinity(), 0.0, false));
}

TEST(ConstraintReport, MergesRowsAndKeepsTheWorst) {
  ConstraintReport r;
  EXPECT_TRUE(r.allHeld());
  r.add(ConstraintKind::kArmSpeed, 1, 0, -1, true, 1.0, 1.05, 1.0);
  r.add(ConstraintKind::kArmSpeed, 1, 0, -1, true, 1.0, 1.125, 1.2);
  r.add(ConstraintKind::kArmSpeed, 1, 0, -1, true, 1.0, 1.01, 1.5);
  r.add(ConstraintKind::kArmSpeed, 2, 0, -1, true, 1.0, 1.067, 1.1);
  r.add(ConstraintKind::kJointPosition, 1, 0, 2, false, 0.05, 0.048, 2.0);
  r.add(ConstraintKind::kJointPosition, 1, 0, 2, true, 1.52, 1.53, 3.0);
  ASSERT_EQ(r.violations.size(), 4u);
  EXPECT_FALSE(r.allHeld());
  const ConstraintViolation& a = r.violations[0];
  EXPECT_EQ(a.count, 3);
  EXPECT_DOUBLE_EQ(a.worst, 1.125);
  EXPECT_DOUBLE_EQ(a.worst_t, 1.2);
  EXPECT_DOUBLE_EQ(a.first_t, 1.0);
  EXPECT_DOUBLE_EQ(a.last_t, 1.5);
  EXPECT_NEAR(a.excess(), 0.125, 1e-15);
  EXPECT_EQ(r.violations[1].agent, 2);
  EXPECT_NEAR(r.violations[2].excess(), 0.002, 1e-15);  // a lower bound
  EXPECT_FALSE(r.violations[2].upper);
  EXPECT_TRUE(r.violations[3].upper);
  // a NaN is the worst there is, and stays so
  r.add(ConstraintKind::kArmSpeed, 1, 0, -1, true, 1.0, std::nan(""), 4.0);
  r.add(ConstraintKind::kArmSpeed, 1, 0, -1, true, 1.0, 2.0, 5.0);
  EXPECT_TRUE(std::isnan(r.violations[0].worst));
  EXPECT_DOUBLE_EQ(r.violations[0].worst_t, 4.0);
  EXPECT_EQ(r.violations[0].count, 5);
}

// A controller that applies a constant wrench to every agent.
SampleController constantInput(double value) {
  return [value](int, double, const Eigen::VectorXd&, std::vector<VecT<double>>& u, RunResult&) {
    for (VecT<double>& ui : u) ui.setConstant(value);
  };
}

RunResult simulateFor(const Scenario& sc, double duration, const SampleController& c) {
  Scenario s = sc;  // keeps any change made through ScenarioTestAccess
  ScenarioTestAccess::duration(s) = duration;
  RunResult init;
  init.agents.resize(static_cast<std::size_t>(s.team().agents()));
  return simulateClosedLoop(s, ClosedLoopOptions{}, c, std::move(init));
}

const ConstraintViolation* find(const ConstraintReport& r, ConstraintKind k, int agent) {
  for (const ConstraintViolation& v : r.violations)
    if (v.kind == k && v.agent == agent) return &v;
  return nullptr;
}

// inputs beyond u_max = 8.5 and a first step of 10 / 0.1 s = 100 against du_max = 40, on every
// agent: each one recorded with its bound, and the rate only in the first interval
TEST(ConstraintMonitor, ReportsInputsAndInputRatesAgainstTheirBounds) {
  const Scenario sc = paperScenario();
  const RunResult r = simulateFor(sc, 0.3, constantInput(10.0));
  EXPECT_EQ(r.constraints.intervals_checked, 3);
  EXPECT_EQ(r.constraints.states_checked, 3 * 10 + 1);
  for (int i = 1; i <= 3; ++i) {
    const ConstraintViolation* in = find(r.constraints, ConstraintKind::kInput, i);
    ASSERT_NE(in, nullptr) << "agent " << i;
    EXPECT_DOUBLE_EQ(in->bound, 8.5);
    EXPECT_DOUBLE_EQ(in->worst, 10.0);
    EXPECT_EQ(in->count, 3);  // task row 0, each interval
    const ConstraintViolation* rate = find(r.constraints, ConstraintKind::kInputRate, i);
    ASSERT_NE(rate, nullptr);
    EXPECT_DOUBLE_EQ(rate->bound, 40.0);
    EXPECT_NEAR(rate->worst, 100.0, 1e-9);
    EXPECT_EQ(rate->count, 1);
    EXPECT_DOUBLE_EQ(rate->first_t, 0.0);
  }
}

// the start state itself: an obstacle on the object's start pose and a joint limit below the
// start configuration are recorded at t = 0 against the true bounds (0 m, the limit), though
// the run's controller does nothing wrong
TEST(ConstraintMonitor, ReportsClearanceAndJointLimitsOfThePlantState) {
  Scenario sc = paperScenario();
  Ellipsoid o;
  const VecT<double>& x0 = sc.spec().object.start;  // [x, y, z, phi]
  o.center = Eigen::Vector3d(x0(0), x0(1), x0(2));
  o.semi_axes = Eigen::Vector3d::Constant(0.2);
  ScenarioTestAccess::obstacles(sc).push_back(o);
  Joint& j = ScenarioTestAccess::team(sc).robots[0].joints[2];  // agent 1's a1 starts at pi/4
  j.upper = 0.5;
  const RunResult r = simulateFor(sc, 0.1, constantInput(0.0));
  const ConstraintViolation* ob = find(r.constraints, ConstraintKind::kObstacleClearance, 0);
  ASSERT_NE(ob, nullptr);
  EXPECT_EQ(ob->other, 2);  // the second obstacle
  EXPECT_DOUBLE_EQ(ob->first_t, 0.0);
  EXPECT_LT(ob->worst, -0.1);
  const ConstraintViolation* jp = find(r.constraints, ConstraintKind::kJointPosition, 1);
  ASSERT_NE(jp, nullptr);
  EXPECT_EQ(jp->index, 2);
  EXPECT_TRUE(jp->upper);
  EXPECT_DOUBLE_EQ(jp->bound, 0.5);
  EXPECT_NEAR(jp->worst, std::acos(-1.0) / 4, 0.05);
  // and nothing is made up: the other agents' joints are inside their limits at t = 0
  EXPECT_EQ(find(r.constraints, ConstraintKind::kJointPosition, 2), nullptr);
}

// a tightened plant bound that the controller does not know: agent 1's base moves along x at
// up to about 0.5 m/s in the paper run's first second, against a speed limit of 0.01 m/s on
// agent 1's plant only (the controllers' models have no base speed limit)
TEST(ConstraintMonitor, ChecksThePlantsBoundsNotTheControllers) {
  Scenario sc = paperScenario();
  sc = sc.edited([&](ScenarioSpec& e) { e.duration = 1.0; });
  ScenarioTestAccess::team(sc).robots[0].joints[0].velocity_limit = 0.01;
  ClosedLoopOptions o;
  o.solver = "sqp-rti";
  const RunResult r = runDecentralized(sc, o);
  const ConstraintViolation* v = find(r.constraints, ConstraintKind::kJointSpeed, 1);
  ASSERT_NE(v, nullptr);
  EXPECT_EQ(v->index, 0);
  EXPECT_DOUBLE_EQ(v->bound, 0.01);
  EXPECT_GT(v->worst, 0.02);
  EXPECT_LT(v->first_t, 0.5);
  EXPECT_EQ(find(r.constraints, ConstraintKind::kJointSpeed, 2), nullptr);
  EXPECT_FALSE(r.constraints.allHeld());
}

// the paper run's first seconds hold every constraint
TEST(ConstraintMonitor, PaperRunHoldsEveryConstraint) {
  Scenario sc = paperScenario();
  sc = sc.edited([&](ScenarioSpec& e) { e.duration = 2.0; });
  ClosedLoopOptions o;
  o.solver = "sqp-rti";
  const RunResult r = runDecentralized(sc, o);
  EXPECT_TRUE(r.constraints.allHeld());
  EXPECT_EQ(r.constraints.states_checked, 20 * 10 + 1);
  EXPECT_EQ(r.constraints.intervals_checked, 20);
}

}  // namespace
}  // namespace cotrans
