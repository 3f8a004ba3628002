// The machine-independent cost unit (sim/cost_unit.hpp) and the in-process message counts the
// scaling study reports (docs/scaling.md). No speed is asserted here: only that the unit is
// measured for every agent and used consistently (benchmarks/ measure speed).
#include "cotrans/sim/cost_unit.hpp"

#include <cmath>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "cotrans/comm/wire_size.hpp"
#include "cotrans/io/results.hpp"
#include "cotrans/io/scenario_generator.hpp"
#include "cotrans/io/scenario_yaml.hpp"
#include "cotrans/sim/closed_loop.hpp"

namespace cotrans {
namespace {

Scenario shortPaper(double duration) {
  Scenario sc = paperScenario();
  return sc.edited([&](ScenarioSpec& e) { e.duration = duration; });
}

TEST(CostUnit, OneEvaluationTakesAPositiveFiniteTimeOnEveryRobot) {
  // the paper's team, and the urdf six-axis arms (6 joints): a longer chain costs more to
  // evaluate, but not 100 times more
  const Scenario paper = paperScenario();
  const std::vector<double> p = agentEvaluationSeconds(paper);
  ASSERT_EQ(p.size(), 3u);
  for (double s : p) {
    EXPECT_TRUE(std::isfinite(s));
    EXPECT_GT(s, 0.0);
    EXPECT_LT(s, 1e-2);  // 10 ms for a 4-joint robot: a broken measurement, not a slow machine
  }
  const Scenario arms = loadScenarioFile(COTRANS_SOURCE_DIR "/scenarios/urdf_arms_6d.yaml");
  const std::vector<double> a = agentEvaluationSeconds(arms);
  ASSERT_EQ(a.size(), 2u);
  for (double s : a) EXPECT_GT(s, 0.0);
  EvaluationCostSettings one;
  one.batches = 1;
  one.batch_s = 1e-4;
  EXPECT_GT(agentTermsEvaluationSeconds(paper.team().robots[0], paper.q0()[0],
                                        VecJ<double>::Zero(4), one),
            0.0);
}

TEST(CostUnit, EveryAgentOfARunHasItsUnitAndTheSummaryUsesIt) {
  ClosedLoopOptions opt;
  opt.solver = "sqp-rti";
  const Scenario sc = shortPaper(0.3);
  const RunResult d = runDecentralized(sc, opt);
  ASSERT_EQ(d.agents.size(), 3u);
  for (const AgentRunStats& a : d.agents) EXPECT_GT(a.model_evaluation_s, 0.0);
  const RunResult c = runCentralized(sc, opt);
  ASSERT_EQ(c.agents.size(), 1u);
  EXPECT_GT(c.agents[0].model_evaluation_s, 0.0);  // the mean over the team's robots
  // the summary: the unit in us and each time divided by it
  const nlohmann::json j = nlohmann::json::parse(summaryJson(sc, d));
  const nlohmann::json& a0 = j["agents"][0];
  const double unit_us = a0["model_evaluation_us"].get<double>();
  EXPECT_NEAR(unit_us, 1e6 * d.agents[0].model_evaluation_s, 1e-9 * unit_us);
  EXPECT_NEAR(a0["solve_cost_evaluations"]["p50"].get<double>(),
              1e3 * a0["solve_time_ms"]["p50"].get<double>() / unit_us, 1e-6);
  EXPECT_NEAR(a0["solve_cost_evaluations"]["max"].get<double>(),
              1e3 * a0["solve_time_ms"]["max"].get<double>() / unit_us, 1e-6);
  EXPECT_TRUE(a0["prefetch_cost_evaluations"].is_object());
  EXPECT_GE(a0["solve_with_prefetch_cost_evaluations"]["p50"].get<double>(),
            a0["solve_cost_evaluations"]["p50"].get<double>());
  EXPECT_FALSE(j["machine"]["cpu"].get<std::string>().empty());
  EXPECT_GT(j["machine"]["cores"].get<int>(), 0);
  // not measured: 0, and null in the summary
  opt.measure_cost_unit = false;
  const RunResult n = runDecentralized(sc, opt);
  for (const AgentRunStats& a : n.agents) EXPECT_EQ(a.model_evaluation_s, 0.0);
  const nlohmann::json jn = nlohmann::json::parse(summaryJson(sc, n));
  EXPECT_TRUE(jn["agents"][0]["model_evaluation_us"].is_null());
  EXPECT_TRUE(jn["agents"][0]["solve_cost_evaluations"].is_null());
}

TEST(CostUnit, InProcessRunsCountEveryPredictionAndItsWireSize) {
  ClosedLoopOptions opt;
  opt.solver = "sqp-rti";
  opt.measure_cost_unit = false;
  const Scenario sc = shortPaper(0.5);
  const RunResult r = runDecentralized(sc, opt);
  const long samples = static_cast<long>(r.agents[0].solve_ms.size());
  ASSERT_EQ(samples, 5);
  // one prediction per agent and instant; their sizes from the plans the agents sent: nq = 4,
  // N + 1 = 6 nodes, the leader's with x_O1 and v_O1 (m = 4)
  EXPECT_EQ(r.transport.predictions_sent, 3 * samples);
  Prediction follower;
  follower.q_hat.assign(6, VecJ<double>::Zero(4));
  follower.qd_hat = follower.q_hat;
  Prediction leader = follower;
  leader.x_O.assign(6, VecT<double>::Zero(4));
  leader.v_O = leader.x_O;
  EXPECT_EQ(r.transport.prediction_bytes,
            samples * static_cast<long>(wireSize(leader) + 2 * wireSize(follower)));
  const nlohmann::json j = nlohmann::json::parse(summaryJson(sc, r));
  EXPECT_EQ(j["transport"]["prediction_bytes"].get<long>(), r.transport.prediction_bytes);
  // the centralized controller sends none
  const RunResult c = runCentralized(sc, opt);
  EXPECT_EQ(c.transport.predictions_sent, 0);
  EXPECT_EQ(c.transport.prediction_bytes, 0);
}

}  // namespace
}  // namespace cotrans
