#include "cotrans/sim/closed_loop.hpp"

#include <gtest/gtest.h>

namespace cotrans {
namespace {

// the first second of the paper run: every solve usable, the inputs inside their bounds, the
// rigid grasp held by the plant, the leader's object moving towards the goal along x
TEST(ClosedLoop, PaperScenarioFirstSecondIsWellFormed) {
  Scenario sc = paperScenario();
  sc.duration = 1.0;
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

}  // namespace
}  // namespace cotrans
