// One solve record for every path that runs agents (agent/run_stats.hpp): the in-process loop,
// the DDS plant reading an agent's status, the centralized controller, the plant's own inputs.
#include <gtest/gtest.h>

#include "cotrans/agent/run_stats.hpp"

namespace cotrans {
namespace {

constexpr InputSource kAllSources[] = {
    InputSource::kSolve,     InputSource::kRecovery,   InputSource::kShiftedPlan,
    InputSource::kBrake,     InputSource::kHold,       InputSource::kPlanKeeper,
    InputSource::kPlantStop, InputSource::kPlantBrake, InputSource::kPassive};

TEST(RunStats, EveryNameReadsBack) {
  for (InputSource s : kAllSources) {
    ASSERT_TRUE(inputSourceFromString(toString(s)).has_value()) << toString(s);
    EXPECT_EQ(*inputSourceFromString(toString(s)), s);
  }
  for (SolveStatus s : {SolveStatus::kSolved, SolveStatus::kAcceptable, SolveStatus::kInfeasible,
                        SolveStatus::kMaxIterations, SolveStatus::kError})
    EXPECT_EQ(solveStatusFromString(toString(s)), s);
  EXPECT_FALSE(inputSourceFromString("teleport"));
  EXPECT_FALSE(inputSourceFromString(""));
  EXPECT_FALSE(solveStatusFromString("Solved"));
  for (FallbackKind k : {FallbackKind::kNone, FallbackKind::kShiftedPlan, FallbackKind::kBrake,
                         FallbackKind::kRecovery})
    EXPECT_STREQ(toString(inputSourceOf(k)), toString(k)) << "solves.csv names them alike";
}

AgentStepResult stepResult(bool fallback, FallbackKind kind, SolveStatus status) {
  AgentStepResult r;
  r.solve.solve_time_s = 0.004;
  r.solve.preparation_time_s = 0.001;
  r.solve.feedback_time_s = 0.003;
  r.solve.iterations = 7;
  r.solve.status = status;
  r.fallback = fallback;
  r.fallback_kind = kind;
  r.tracking_residual = 0.25;
  r.leader_plan_infeasible = true;
  r.prefetch_time_s = 0.002;
  return r;
}

TEST(RunStats, AStepIsRecordedWithItsSourceAndAHoldOnlyWhenItsSolveWasUsed) {
  const SolveRecord used =
      solveRecord(stepResult(false, FallbackKind::kNone, SolveStatus::kSolved));
  EXPECT_EQ(used.source, InputSource::kSolve);
  EXPECT_DOUBLE_EQ(used.solve_ms, 4.0);
  EXPECT_DOUBLE_EQ(used.preparation_ms, 1.0);
  EXPECT_DOUBLE_EQ(used.feedback_ms, 3.0);
  ASSERT_TRUE(used.prefetch_ms.has_value());
  EXPECT_DOUBLE_EQ(*used.prefetch_ms, 2.0);
  EXPECT_EQ(used.iterations, 7);
  EXPECT_EQ(used.status, SolveStatus::kSolved);
  EXPECT_EQ(solveRecord(stepResult(false, FallbackKind::kNone, SolveStatus::kSolved), true).source,
            InputSource::kHold);
  // a hold whose solve was not usable is the fallback it applied
  EXPECT_EQ(
      solveRecord(stepResult(true, FallbackKind::kBrake, SolveStatus::kInfeasible), true).source,
      InputSource::kBrake);
  CentralizedStepResult c;
  c.solve.status = SolveStatus::kMaxIterations;
  c.fallback = true;
  c.fallback_kind = FallbackKind::kRecovery;
  const SolveRecord team = solveRecord(c);
  EXPECT_EQ(team.source, InputSource::kRecovery);
  EXPECT_FALSE(team.prefetch_ms.has_value()) << "the centralized controller prefetches nothing";
}

TEST(RunStats, AppendCountsEverySourceAlike) {
  AgentRunStats st;
  for (InputSource s : kAllSources) {
    SolveRecord r = fromAgent(s) ? SolveRecord{} : plantRecord(s);
    if (fromAgent(s))
      r.status = s == InputSource::kBrake ? SolveStatus::kInfeasible : SolveStatus::kSolved;
    r.source = s;
    r.tracking_residual = s == InputSource::kHold ? 0.5 : 0.1;
    st.append(r);
  }
  ASSERT_EQ(st.instants(), 9);
  for (const auto* series :
       {&st.solve_ms, &st.preparation_ms, &st.feedback_ms, &st.tracking_residual})
    EXPECT_EQ(series->size(), 9u);
  EXPECT_EQ(st.iterations.size(), 9u);
  EXPECT_EQ(st.status.size(), 9u);
  EXPECT_EQ(st.fallbacks, 3) << "recovery, shifted plan, brake";
  EXPECT_EQ(st.failures, 3);
  EXPECT_EQ(st.brakes, 1);
  EXPECT_EQ(st.recoveries, 1);
  EXPECT_EQ(st.infeasible, 1);
  EXPECT_DOUBLE_EQ(st.max_tracking_residual, 0.5);
  EXPECT_STREQ(st.statusName(0), "solved");
  EXPECT_STREQ(st.statusName(3), "infeasible");
  EXPECT_STREQ(st.statusName(5), "no-input");
  EXPECT_STREQ(st.statusName(8), "passive");
  // the records of the agent's solves had no prefetch time: none is kept after them either
  EXPECT_TRUE(st.prefetch_ms.empty());
  AgentRunStats in_process;
  in_process.append(solveRecord(stepResult(false, FallbackKind::kNone, SolveStatus::kSolved)));
  in_process.append(plantRecord(InputSource::kPlanKeeper));
  EXPECT_EQ(in_process.prefetch_ms, (std::vector<double>{2.0, 0.0}));
}

TEST(RunStats, AStatusCarriesTheRecordTheAgentMade) {
  for (InputSource s : kAllSources) {
    if (!fromAgent(s)) continue;
    const bool fallback = isFallback(s);
    const FallbackKind kind = s == InputSource::kRecovery      ? FallbackKind::kRecovery
                              : s == InputSource::kShiftedPlan ? FallbackKind::kShiftedPlan
                              : s == InputSource::kBrake       ? FallbackKind::kBrake
                                                               : FallbackKind::kNone;
    const SolveRecord made = solveRecord(
        stepResult(fallback, kind, fallback ? SolveStatus::kInfeasible : SolveStatus::kSolved),
        s == InputSource::kHold);
    ASSERT_EQ(made.source, s);
    AgentStatus status;
    writeRecord(made, status);
    const SolveRecord got = recordOf(status);
    EXPECT_EQ(got.source, made.source);
    EXPECT_EQ(got.status, made.status);
    EXPECT_EQ(got.solve_ms, made.solve_ms);
    EXPECT_EQ(got.preparation_ms, made.preparation_ms);
    EXPECT_EQ(got.feedback_ms, made.feedback_ms);
    EXPECT_EQ(got.iterations, made.iterations);
    EXPECT_EQ(got.tracking_residual, made.tracking_residual);
    EXPECT_EQ(got.leader_plan_infeasible, made.leader_plan_infeasible);
    EXPECT_FALSE(got.prefetch_ms.has_value());
    EXPECT_EQ(status.infeasible, fallback);
    // the plant files the same counts from the status as the agent's own record gives
    AgentRunStats agent, plant;
    agent.append(made);
    plant.append(got);
    EXPECT_EQ(agent.fallbacks, plant.fallbacks);
    EXPECT_EQ(agent.brakes, plant.brakes);
    EXPECT_EQ(agent.recoveries, plant.recoveries);
    EXPECT_EQ(agent.infeasible, plant.infeasible);
    EXPECT_EQ(agent.source, plant.source);
    EXPECT_EQ(agent.status, plant.status);
  }
}

}  // namespace
}  // namespace cotrans
