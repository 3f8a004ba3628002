// One agent's sampling instant (sim/decentralized_agent.hpp): what the in-process loop and the
// agent process share.
#include <algorithm>
#include <cmath>
#include <vector>

#include <gtest/gtest.h>

#include "cotrans/sim/decentralized_agent.hpp"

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
  DecentralizedAgent a(sc, 1, makeSolver("sqp-rti", sc.solver));
  const Eigen::VectorXd x = teamState(sc.team, sc.q0);
  const AgentStepResult r = a.brake(x);
  EXPECT_TRUE(r.fallback);
  EXPECT_EQ(r.fallback_kind, FallbackKind::kBrake);
  EXPECT_TRUE((r.u.cwiseAbs().array() <= sc.settingsOf(1).u_max.array() + 1e-12).all());
  EXPECT_TRUE(a.u() == r.u);
  EXPECT_THROW(DecentralizedAgent(sc, 3, makeSolver("sqp-rti", sc.solver)), std::invalid_argument);
}

TEST(DecentralizedAgent, AFollowerWithoutTheLeadersPlanIsAnError) {
  const Scenario sc = paperScenario();
  DecentralizedAgent a(sc, 1, makeSolver("sqp-rti", sc.solver));
  const Eigen::VectorXd x = teamState(sc.team, sc.q0);
  EXPECT_THROW(a.step(
                   0, 0.0, x, [](int) { return nullptr; }, nullptr),
               std::invalid_argument);
}

TEST(DecentralizedAgent, HoldingAtRestUnderTheGravityLoadPlansToStayAtRest) {
  const Scenario sc = paperScenario();
  const Eigen::VectorXd x = teamState(sc.team, sc.q0);
  for (int id = 0; id < 2; ++id) {
    DecentralizedAgent a(sc, id, makeSolver("sqp", sc.solver));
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
  const Eigen::VectorXd x = teamState(sc.team, sc.q0);
  PlantFallback f(sc, 0);
  std::vector<VecT<double>> plan;
  for (int k = 0; k < 3; ++k) plan.push_back(VecT<double>::Constant(sc.team.m(), 0.1 * k));
  f.keep(10, plan);
  VecT<double> u = plan[0];
  EXPECT_EQ(f.apply(11, x, u), PlantFallback::Kind::kPlanKeeper);
  EXPECT_EQ(u, plan[1]) << "u_1 of the plan made at instant 10";
  EXPECT_EQ(f.apply(12, x, u), PlantFallback::Kind::kPlanKeeper);
  EXPECT_EQ(u, plan[2]);
  // a later (late) plan that starts far from the input applied: clipped to the rate bound
  f.keep(11, {VecT<double>::Constant(sc.team.m(), 50.0), VecT<double>::Constant(sc.team.m(), 50.0),
              VecT<double>::Constant(sc.team.m(), 50.0)});
  const VecT<double> before = u;
  EXPECT_EQ(f.apply(13, x, u), PlantFallback::Kind::kPlanKeeper);
  for (Eigen::Index c = 0; c < u.size(); ++c) {
    EXPECT_NEAR(u(c), std::min(before(c) + step, st.u_max(c)), 1e-12) << c;
  }
  // the plan has run out at instant 14: the robot's own stop, inside the input box
  VecT<double> v = VecT<double>::Zero(sc.team.m());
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

}  // namespace
}  // namespace cotrans
