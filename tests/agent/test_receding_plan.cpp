// The plan both controllers keep between sampling instants (agent/receding_plan.hpp). The
// decision on a solve (solveOrFallBack) is tested through the controllers
// (tests/agent/test_controllers.cpp: shifted plan, brake, recovery).
#include <gtest/gtest.h>

#include "cotrans/agent/receding_plan.hpp"

namespace cotrans {
namespace {

// w = [x_0, u_0, x_1, u_1, x_2, u_2, x_3] with nx = 2, nu = 1, N = 3: entry k*3 + c
NlpPoint planPoint() {
  NlpPoint p;
  p.w = Eigen::VectorXd::LinSpaced(11, 0.0, 10.0);
  return p;
}

TEST(RecedingPlan, WarmStartsFromTheShiftedPlanWithTheMeasuredState) {
  RecedingPlan plan(3, 2, 1);
  const Eigen::VectorXd guess = Eigen::VectorXd::Constant(11, -1.0);
  const Eigen::Vector2d x0(7.5, 8.5);
  NlpPoint s = plan.warmStart(guess, 0, x0);
  EXPECT_EQ(s.w.head(2), x0) << "no plan: the guess with the measured x_0";
  EXPECT_EQ(s.w.tail(9), guess.tail(9));
  plan.adopt(planPoint());
  ASSERT_TRUE(plan.has());
  EXPECT_EQ(plan.age(), 0);
  s = plan.warmStart(guess, 0, x0);
  EXPECT_EQ(s.w, (Eigen::VectorXd(11) << 7.5, 8.5, 5, 6, 7, 8, 9, 10, 8, 9, 10).finished())
      << "stages shifted by one, u_{N-1} and x_N held, x_0 measured";
  EXPECT_EQ(plan.shifted(), shiftPlan(planPoint().w, 3, 2, 1));
}

TEST(RecedingPlan, AFailedSolveShiftsThePlanWhileItLastsThenDropsIt) {
  RecedingPlan plan(3, 2, 1);
  EXPECT_FALSE(plan.shiftAfterFailure()) << "no plan: brake";
  plan.adopt(planPoint());
  EXPECT_TRUE(plan.shiftAfterFailure());
  EXPECT_EQ(plan.age(), 1);
  EXPECT_EQ(plan.w(), shiftPlan(planPoint().w, 3, 2, 1));
  EXPECT_TRUE(plan.shiftAfterFailure());
  EXPECT_EQ(plan.age(), 2);
  EXPECT_FALSE(plan.shiftAfterFailure()) << "u_{N-1} was the last input of the plan";
  EXPECT_FALSE(plan.has());
  plan.adopt(planPoint());
  EXPECT_EQ(plan.age(), 0) << "a usable solve renews it";
}

TEST(RecedingPlan, AStallAgesThePlanAndDropsWhatIsUsedUp) {
  RecedingPlan plan(3, 2, 1);
  plan.elapse(2);
  EXPECT_FALSE(plan.has());
  plan.adopt(planPoint());
  plan.elapse(0);
  EXPECT_EQ(plan.age(), 0);
  plan.elapse(2);
  ASSERT_TRUE(plan.has());
  EXPECT_EQ(plan.age(), 2);
  EXPECT_EQ(plan.w(), shiftPlan(shiftPlan(planPoint().w, 3, 2, 1), 3, 2, 1));
  plan.elapse(1);
  EXPECT_FALSE(plan.has()) << "nothing of it left";
  plan.adopt(planPoint());
  plan.clear();
  EXPECT_FALSE(plan.has());
}

}  // namespace
}  // namespace cotrans
