// The plant side's plan keeper: the last received plan read shifted by the instants elapsed,
// newer plans replace older ones, nothing is applied after the plan ran out.
#include <vector>

#include <gtest/gtest.h>

#include "cotrans/agent/plan_keeper.hpp"

namespace cotrans {
namespace {

std::vector<VecT<double>> plan(int k, double base) {
  std::vector<VecT<double>> p;
  for (int i = 0; i < k; ++i) p.push_back(VecT<double>::Constant(3, base + i));
  return p;
}

TEST(PlanKeeper, InputAtIsThePlanShiftedByTheInstantsElapsedUntilItRunsOut) {
  PlanKeeper keeper;
  EXPECT_EQ(keeper.inputAt(0), nullptr) << "no plan yet";
  EXPECT_EQ(keeper.sample(), -1);
  ASSERT_TRUE(keeper.keep(10, plan(5, 100.0)));  // u_0..u_4 = 100..104, made at instant 10
  EXPECT_EQ(keeper.inputAt(9), nullptr) << "an instant before the plan";
  for (int j = 10; j < 15; ++j) {
    const VecT<double>* u = keeper.inputAt(j);
    ASSERT_NE(u, nullptr) << j;
    EXPECT_EQ(u->size(), 3);
    EXPECT_EQ((*u)(0), 100.0 + (j - 10)) << "u_{j - s}";
    EXPECT_EQ(keeper.remaining(j), 15 - j);
  }
  EXPECT_EQ(keeper.inputAt(15), nullptr) << "the plan ran out: the brake's turn";
  EXPECT_EQ(keeper.remaining(15), 0);
  EXPECT_EQ(keeper.remaining(40), 0);
}

TEST(PlanKeeper, ANewerPlanReplacesTheKeptOneAndAnOlderOneIsIgnored) {
  PlanKeeper keeper;
  ASSERT_TRUE(keeper.keep(4, plan(5, 0.0)));
  EXPECT_FALSE(keeper.keep(3, plan(5, 50.0))) << "older: a late input of an earlier instant";
  EXPECT_FALSE(keeper.keep(4, plan(5, 50.0))) << "the same instant again: a duplicate";
  EXPECT_EQ((*keeper.inputAt(5))(1), 1.0);
  ASSERT_TRUE(keeper.keep(6, plan(3, 20.0)));
  EXPECT_EQ(keeper.sample(), 6);
  EXPECT_EQ(keeper.inputAt(5), nullptr);
  EXPECT_EQ((*keeper.inputAt(8))(2), 22.0);
  EXPECT_EQ(keeper.inputAt(9), nullptr) << "a shorter plan (a shifted fallback) lasts less";
  // an agent that braked has no plan: nothing left to apply
  ASSERT_TRUE(keeper.keep(7, {}));
  EXPECT_EQ(keeper.inputAt(7), nullptr);
  EXPECT_EQ(keeper.inputAt(8), nullptr);
  keeper.clear();
  EXPECT_EQ(keeper.sample(), -1);
  EXPECT_TRUE(keeper.keep(0, plan(1, 0.0)));
}

TEST(PlanKeeper, FlattenedInputsRoundTripAndAPartialInputIsRefused) {
  const std::vector<VecT<double>> p = plan(4, 1.5);
  const std::vector<double> flat = flattenInputs(p);
  ASSERT_EQ(flat.size(), 12u);
  EXPECT_EQ(flat[3], 2.5) << "node-major: u_1 starts at entry m";
  const std::vector<VecT<double>> back = unflattenInputs(flat, 3);
  ASSERT_EQ(back.size(), 4u);
  for (std::size_t k = 0; k < back.size(); ++k) EXPECT_EQ(back[k], p[k]);
  EXPECT_TRUE(unflattenInputs({}, 3).empty());
  EXPECT_THROW(unflattenInputs(std::vector<double>(7, 0.0), 3), std::invalid_argument);
}

}  // namespace
}  // namespace cotrans
