// One agent's sampling instant (sim/decentralized_agent.hpp): what the in-process loop and the
// agent process share.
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

}  // namespace
}  // namespace cotrans
