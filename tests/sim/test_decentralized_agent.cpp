// One agent's sampling instant (agent/decentralized_agent.hpp; the plant side:
// sim/plant_fallback.hpp): what the in-process loop and the agent process share.
#include <algorithm>
#include <cmath>
#include <vector>

#include <gtest/gtest.h>

#include "../alloc_counter.hpp"
#include "../scenario_access.hpp"
#include "cotrans/io/scenario_yaml.hpp"
#include "cotrans/sim/plant_fallback.hpp"

namespace cotrans {
namespace {

TEST(DecentralizedAgent, OlderPredictionsAreReadShiftedWithTheLastNodeHeld) {
  // made at instant 3, read at 5 over 6 nodes: nodes 2, 3, 4, 5, 5, 5
  const std::vector<std::size_t> expect = {2, 3, 4, 5, 5, 5};
  for (int k = 0; k < 6; ++k)
    EXPECT_EQ(shiftedNode(k, 3, 5, 6), expect[static_cast<std::size_t>(k)]);
  for (int k = 0; k < 6; ++k) EXPECT_EQ(shiftedNode(k, 5, 5, 6), static_cast<std::size_t>(k));
}

TEST(DecentralizedAgent, BrakingFromRestHoldsTheGravityLoadWithinTheBounds) {
  const Scenario sc = paperScenario();
  DecentralizedAgent a(sc.teamTask(), 1, makeSolver("sqp-rti", sc.solver()));
  const Eigen::VectorXd x = teamState(sc.team(), sc.q0());
  const AgentStepResult r = a.brake(x);
  EXPECT_TRUE(r.fallback);
  EXPECT_EQ(r.fallback_kind, FallbackKind::kBrake);
  EXPECT_TRUE((r.u.cwiseAbs().array() <= sc.settingsOf(1).u_max.array() + 1e-12).all());
  EXPECT_TRUE(a.u() == r.u);
  EXPECT_THROW(DecentralizedAgent(sc.teamTask(), 3, makeSolver("sqp-rti", sc.solver())),
               std::invalid_argument);
}

// a goal sent while the team runs (docs/transport.md, "ROS 2 out of the box"): the leader steers
// to it from its next step, set without a heap allocation; another dimension is an error
TEST(DecentralizedAgent, SetGoalIsTheLeadersNextGoalWithoutAllocating) {
  const Scenario sc = paperScenario();
  DecentralizedAgent a(sc.teamTask(), 0, makeSolver("sqp-rti", sc.solver()));
  EXPECT_TRUE(a.goal() == sc.x_des());
  VecT<double> g = sc.x_des();
  g(0) = 4.0;
  {
    test::CountAllocations guard;
    a.setGoal(g);
    EXPECT_EQ(guard.count(), 0);
  }
  EXPECT_TRUE(a.goal() == g);
  EXPECT_THROW(a.setGoal(VecT<double>::Zero(3)), std::invalid_argument);
  const Eigen::VectorXd x = teamState(sc.team(), sc.q0());
  (void)a.step(
      0, 0.0, x, [](int) { return nullptr; }, nullptr);
  const Prediction p = a.prediction(0, 0.0);
  ASSERT_FALSE(p.x_O.empty());
  // the plan heads for x = 4 m: the object's predicted x grows from the start
  EXPECT_GT(p.x_O.back()(0), p.x_O.front()(0));
}

TEST(DecentralizedAgent, AFollowerWithoutTheLeadersPlanIsAnError) {
  const Scenario sc = paperScenario();
  DecentralizedAgent a(sc.teamTask(), 1, makeSolver("sqp-rti", sc.solver()));
  const Eigen::VectorXd x = teamState(sc.team(), sc.q0());
  EXPECT_THROW(a.step(
                   0, 0.0, x, [](int) { return nullptr; }, nullptr),
               std::invalid_argument);
}

TEST(DecentralizedAgent, HoldingAtRestUnderTheGravityLoadPlansToStayAtRest) {
  const Scenario sc = paperScenario();
  const Eigen::VectorXd x = teamState(sc.team(), sc.q0());
  for (int id = 0; id < 2; ++id) {
    DecentralizedAgent a(sc.teamTask(), id, makeSolver("sqp", sc.solver()));
    // the braking input at rest ramps to the gravity load within the input-rate bound
    for (int k = 0; k < 20; ++k) a.brake(x);
    const VecT<double> pose = a.objectPose(x);
    const AgentStepResult r = a.step(
        0, 0.0, x, [](int) { return nullptr; }, nullptr, &pose);
    EXPECT_FALSE(r.fallback) << "agent " << id + 1;
    const Prediction p = a.prediction(0, 0.0);
    double v = 0.0;
    for (const VecJ<double>& qd : p.qd_hat) v = std::max(v, qd.cwiseAbs().maxCoeff());
    EXPECT_LT(v, 1e-3) << "agent " << id + 1 << " stays at rest";
  }
}

// The plant's stand-in for an agent without an input: the kept plan shifted while it lasts,
// kept within the rate bound around the input applied last when a newer plan replaces the one
// followed; then the robot's own stop (its FHOCP toward rest), within the bounds.
TEST(PlantFallback, KeptPlanWithinTheRateBoundThenTheRobotsOwnStop) {
  const Scenario sc = paperScenario();
  const AgentOcpSettings& st = sc.settingsOf(0);
  const double step = st.du_max * st.dt;
  ASSERT_TRUE(std::isfinite(step));
  const Eigen::VectorXd x = teamState(sc.team(), sc.q0());
  PlantFallback f(sc, 0);
  std::vector<VecT<double>> plan;
  for (int k = 0; k < 3; ++k) plan.push_back(VecT<double>::Constant(sc.team().m(), 0.1 * k));
  f.keep(10, plan);
  VecT<double> u = plan[0];
  EXPECT_EQ(f.apply(11, x, u), PlantFallback::Kind::kPlanKeeper);
  EXPECT_EQ(u, plan[1]) << "u_1 of the plan made at instant 10";
  EXPECT_EQ(f.apply(12, x, u), PlantFallback::Kind::kPlanKeeper);
  EXPECT_EQ(u, plan[2]);
  // a later (late) plan that starts far from the input applied: clipped to the rate bound
  f.keep(11,
         {VecT<double>::Constant(sc.team().m(), 50.0), VecT<double>::Constant(sc.team().m(), 50.0),
          VecT<double>::Constant(sc.team().m(), 50.0)});
  const VecT<double> before = u;
  EXPECT_EQ(f.apply(13, x, u), PlantFallback::Kind::kPlanKeeper);
  for (Eigen::Index c = 0; c < u.size(); ++c) {
    EXPECT_NEAR(u(c), std::min(before(c) + step, st.u_max(c)), 1e-12) << c;
  }
  // the plan has run out at instant 14: the robot's own stop, inside the input box
  VecT<double> v = VecT<double>::Zero(sc.team().m());
  int stops = 0;
  for (int j = 14; j < 40; ++j) {
    const VecT<double> prev = v;
    const PlantFallback::Kind k = f.apply(j, x, v);
    EXPECT_NE(k, PlantFallback::Kind::kPlanKeeper) << j;
    stops += k == PlantFallback::Kind::kStop ? 1 : 0;
    EXPECT_LE(v.cwiseAbs().maxCoeff(), st.u_max.maxCoeff() + 1e-9) << j;
    EXPECT_LE((v - prev).cwiseAbs().maxCoeff(), step + 1e-6) << j;
  }
  EXPECT_EQ(stops, 26) << "every stop solve usable (no brake) for the leader at rest";
  EXPECT_STREQ(toString(PlantFallback::Kind::kStop), "plant-stop");
}

// The plant's fallbacks are decided for the team: robots without input follow their kept plans
// only while every one of them has one; when one has none, all of them stop, their plans are
// dropped, and a late plan made before the stop began is not taken up again.
TEST(PlantFallback, TheTeamStopsTogetherWhenOneRobotWithoutInputHasNoPlan) {
  const Scenario sc = paperScenario();
  const int N = sc.team().agents();
  const int m = sc.team().m();
  const Eigen::VectorXd x = teamState(sc.team(), sc.q0());
  std::vector<PlantFallback> side;
  for (int i = 0; i < N; ++i) side.emplace_back(sc, i);
  const std::vector<VecT<double>> plan(4, VecT<double>::Zero(m));
  side[0].keep(10, plan);
  side[1].keep(10, std::vector<VecT<double>>(2, VecT<double>::Zero(m)));  // lasts to 11
  side[2].keep(10, plan);
  std::vector<VecT<double>> u(static_cast<std::size_t>(N), VecT<double>::Zero(m));
  std::vector<PlantFallback::Kind> kinds(static_cast<std::size_t>(N), PlantFallback::Kind::kBrake);
  // instant 11: robots 1 and 2 (0-based 0, 1) without input, both with a plan
  applyPlantFallbacks(11, x, {1, 1, 0}, side, u, kinds);
  EXPECT_EQ(kinds[0], PlantFallback::Kind::kPlanKeeper);
  EXPECT_EQ(kinds[1], PlantFallback::Kind::kPlanKeeper);
  EXPECT_EQ(kinds[2], PlantFallback::Kind::kBrake) << "a robot with input is left alone";
  // instant 12: robot 1's plan has run out, robot 0's has not: both stop
  applyPlantFallbacks(12, x, {1, 1, 0}, side, u, kinds);
  EXPECT_NE(kinds[0], PlantFallback::Kind::kPlanKeeper);
  EXPECT_NE(kinds[1], PlantFallback::Kind::kPlanKeeper);
  EXPECT_FALSE(side[0].hasPlan(13)) << "the stopped robot's plan is dropped";
  EXPECT_TRUE(side[2].hasPlan(13)) << "robot 2 had its input: its plan stays";
  // a late plan made at 11, before the stop began at 12: not taken up
  side[0].keep(11, plan);
  EXPECT_FALSE(side[0].hasPlan(13));
  // a plan made during the stop is
  side[0].keep(13, plan);
  EXPECT_TRUE(side[0].hasPlan(13));
  // a single robot without input follows its plan while it lasts (the others have input)
  applyPlantFallbacks(13, x, {1, 0, 0}, side, u, kinds);
  EXPECT_EQ(kinds[0], PlantFallback::Kind::kPlanKeeper);
  EXPECT_THROW(applyPlantFallbacks(13, x, {1, 0}, side, u, kinds), std::invalid_argument);
}

// The plant's test of kept plans (BrakeCheck): the same plans, pushing the object along +x for
// four instants, pass with the obstacle far away and fail when the obstacle is close enough
// ahead that the team, once the plans end, cannot be braked short of it (although the start is
// clear); with no plans at all the team at rest passes at once.
TEST(BrakeCheck, PlansThatEndTooCloseToAnObstacleToBrakeAreRefused) {
  Scenario sc = paperScenario();
  const int N = sc.team().agents();
  const Eigen::VectorXd x = teamState(sc.team(), sc.q0());
  TeamData td(sc.team());
  std::vector<VecT<double>> u(static_cast<std::size_t>(N));
  std::vector<PlantFallback> side;
  Eigen::Vector3d p_O = Eigen::Vector3d::Zero();
  for (int i = 0; i < N; ++i) {
    const auto ui = static_cast<std::size_t>(i);
    CoupledAgentData d(sc.agents()[ui]);
    const int n = sc.team().robots[ui].nq();
    computeCoupledTerms(sc.agents()[ui], d, x.segment(sc.team().stateOffset(i), n),
                        x.segment(sc.team().stateOffset(i) + n, n));
    u[ui] = gravityCompensatingInput(d);  // holds the team at rest
    if (i == 0) p_O = d.grasp.p_O;
    side.emplace_back(sc, i);
  }
  {
    BrakeCheck check(sc);
    EXPECT_TRUE(check.plansThenBrakeHold(0, x, u, side)) << "no plans: at rest already";
    EXPECT_EQ(check.planInstants(), 0);
  }
  for (int i = 0; i < N; ++i) {
    VecT<double> push = u[static_cast<std::size_t>(i)];
    push(0) += 4.0;
    side[static_cast<std::size_t>(i)].keep(0, std::vector<VecT<double>>(4, push));
  }
  auto checkWithObstacleAt = [&](double ahead, double& clearance_at_start) {
    ScenarioTestAccess::obstacles(sc).front().center = p_O + Eigen::Vector3d(ahead, 0.0, 0.0);
    ConstraintReport start;
    checkHardConstraints(sc, td, x, 0.0, start);
    clearance_at_start = start.allHeld() ? 1.0 : -1.0;
    BrakeCheck check(sc);
    const bool ok = check.plansThenBrakeHold(0, x, u, side);
    EXPECT_EQ(check.planInstants(), 4);
    if (!ok) {
      EXPECT_FALSE(check.lastReport().allHeld());
      if (!check.lastReport().allHeld()) {
        EXPECT_EQ(check.lastReport().violations.front().kind, ConstraintKind::kObstacleClearance);
      }
    }
    return ok;
  };
  double clear = 0.0;
  EXPECT_TRUE(checkWithObstacleAt(20.0, clear));
  EXPECT_GT(clear, 0.0);
  EXPECT_FALSE(checkWithObstacleAt(1.6, clear));
  EXPECT_GT(clear, 0.0) << "the start itself is clear";
  // applyPlantFallbacks with the check: the robots without input do not start on such plans
  std::vector<PlantFallback::Kind> kinds(static_cast<std::size_t>(N),
                                         PlantFallback::Kind::kPlanKeeper);
  BrakeCheck check(sc);
  EXPECT_TRUE(applyPlantFallbacks(0, x, {1, 0, 0}, side, u, kinds, &check));
  EXPECT_NE(kinds[0], PlantFallback::Kind::kPlanKeeper);
}

}  // namespace
}  // namespace cotrans
