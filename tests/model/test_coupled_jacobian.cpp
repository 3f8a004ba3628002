#include "cotrans/model/coupled_jacobian.hpp"

#include <algorithm>
#include <cstdio>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <Eigen/SVD>

#include "../team_fixtures.hpp"
#include "../test_util.hpp"
#include "cotrans/common/dual.hpp"

namespace cotrans {
namespace {

using D8 = Dual<8>;

// an agent of the six-joint test chain (tests/team_fixtures.hpp) carrying a box, with the
// chain's full 6-D task (n = m = 6)
CoupledAgentModel sixJointAgent(int prismatic) {
  CoupledAgentModel a;
  a.robot = test::sixJointArm(prismatic);
  a.object.name = "box";
  a.object.mass = 1.5;
  a.object.inertia = Eigen::Vector3d(0.03, 0.04, 0.05).asDiagonal();
  a.object.task = a.robot.task;
  a.grasp.p_EO = Eigen::Vector3d(0.05, -0.1, 0.2);
  a.grasp.R_EO = Eigen::AngleAxisd(0.4, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  a.c = 0.4;
  return a;
}

// a passive load on the agent (model/coupled.hpp PassiveLoad): a positive definite M_L and a
// bias b_L, as passiveLoad (team.hpp) would hand it over
CoupledAgentModel withPassiveLoad(CoupledAgentModel a, std::mt19937& rng) {
  const int m = a.m();
  const MatD X = test::randomVector<Eigen::VectorXd>(m * m, rng).reshaped(m, m);
  a.load.M_L = X * X.transpose() + 0.5 * MatD::Identity(m, m);
  a.load.b_L = test::randomVector(m, rng, 3.0).head(m);
  a.robot.name += "+load";
  return a;
}

// every agent the OCPs meet: the paper's three (n = m = 4), the aerial manipulators (n = 9 >
// m = 6, the null-space controller), the six-joint chain with a prismatic joint at the base and
// in mid-chain (n = m = 6), and the paper and aerial agents with a passive load
std::vector<CoupledAgentModel> testAgents() {
  std::vector<CoupledAgentModel> agents = test::paperTeam().agents;
  const test::AerialTeam at = test::makeAerialTeam();
  agents.insert(agents.end(), at.agents.begin(), at.agents.end());
  // the indices from memory, not as constants: GCC 12 propagates a constant into
  // test::sixJointArm and then warns (falsely) -Wrestrict on its "six_p" + std::to_string
  const std::vector<int> prismatic_at = {0, 3};
  for (const int p : prismatic_at) agents.push_back(sixJointAgent(p));
  std::mt19937 rng(21);
  agents.push_back(withPassiveLoad(agents[0], rng));
  agents.push_back(withPassiveLoad(at.agents[1], rng));
  // with buoyancy (docs/model.md, "Buoyancy"): the underwater vehicle-manipulator, and a paper
  // agent whose links displace water
  CoupledAgentModel uw = at.agents[0];
  uw.robot = test::underwaterManipulator();
  agents.push_back(uw);
  CoupledAgentModel wet = agents[0];
  wet.robot = test::withBuoyancy(wet.robot);
  agents.push_back(wet);
  return agents;
}

// the condition number of the task Jacobian J_i at q: the rounding of both Jacobians grows
// with it (M_i = (J B^-1 J^T)^-1), so near a singular J they agree only to cond(J)^2 times eps
double taskJacobianCondition(const RobotModel& robot, const VecJ<double>& q) {
  RobotData d(robot);
  forwardKinematics(robot, d, q);
  computeJacobian(robot, d);
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd{Eigen::MatrixXd(d.J)};
  const Eigen::VectorXd s = svd.singularValues();
  return s(0) / s(s.size() - 1);
}

// random joint positions where cond(J_i) <= 30 (rejection sampling): away from the singular
// configurations, where no two exact first derivatives in double agree to 1e-10 entry by entry
VecJ<double> wellConditionedConfiguration(const RobotModel& robot, std::mt19937& rng) {
  for (;;) {
    const VecJ<double> q = test::randomConfiguration(robot, rng, 2.0, 0.1);
    if (taskJacobianCondition(robot, q) <= 30.0) return q;
  }
}

// the largest |a - b| / (1 + |b|) over the entries
double worstPerEntry(const MatD& a, const MatD& b) {
  return ((a - b).array().abs() / (1.0 + b.array().abs())).maxCoeff();
}

// 1e-10 on every entry, relative with an absolute floor (test::nearRelative): both Jacobians
// are exact to first order and computed in double, so they differ by rounding only; an error in
// a formula shows as 1e-3 or more at these random states
constexpr double kTol = 1e-10;

TEST(CoupledJacobian, AnalyticMatchesDualOnEveryRobot) {
  std::mt19937 rng(17);
  for (const CoupledAgentModel& a : testAgents()) {
    auto d8 = std::make_unique<CoupledAgentDataTpl<D8>>(a);
    auto w = std::make_unique<CoupledJacobianWork>(a);
    double worst = 0.0;
    for (int trial = 0; trial < 8; ++trial) {
      VecX<double> x(a.nx());
      x.head(a.nq()) = wellConditionedConfiguration(a.robot, rng);
      x.tail(a.nq()) = test::randomVector(a.nq(), rng, 1.5);
      if (trial == 0) x.tail(a.nq()).setZero();  // at rest too
      const VecT<double> u = test::randomVector(a.m(), rng, 5.0).head(a.m());
      VecX<double> f_ad, f_an;
      MatD A_ad, B_ad, A_an, B_an;
      coupledDynamicsJacobian(a, *d8, x, u, f_ad, A_ad, B_ad);
      coupledDynamicsJacobianAnalytic(a, *w, x, u, f_an, A_an, B_an);
      EXPECT_TRUE(test::nearRelative(f_an, f_ad, kTol)) << a.robot.name << " f, trial " << trial;
      EXPECT_TRUE(test::nearRelative(A_an, A_ad, kTol)) << a.robot.name << " fx, trial " << trial;
      EXPECT_TRUE(test::nearRelative(B_an, B_ad, kTol)) << a.robot.name << " fu, trial " << trial;
      worst = std::max(
          {worst, worstPerEntry(f_an, f_ad), worstPerEntry(A_an, A_ad), worstPerEntry(B_an, B_ad)});
    }
    std::printf("[ max err  ] %s (n %d, m %d): %.3g entry by entry\n", a.robot.name.c_str(), a.nq(),
                a.m(), worst);
  }
}

// the agent terms agentTermsAsDual builds are those computeAgentTerms gives in Dual<8>, value and
// derivative, in every pass (the aerial manipulator's 18 directions: 8 + 8 + 2, a ragged last
// pass whose unused directions must be zero)
TEST(CoupledJacobian, AgentTermsAsDualEqualTheDualAgentTerms) {
  std::mt19937 rng(23);
  for (const CoupledAgentModel& a : testAgents()) {
    const int n = a.nq();
    RobotData d(a.robot);
    AgentTermsDerivatives dd(a.robot);
    auto ref = std::make_unique<RobotDataTpl<D8>>(a.robot);
    auto got = std::make_unique<RobotDataTpl<D8>>(a.robot);
    VecX<double> x(2 * n);
    x << wellConditionedConfiguration(a.robot, rng), test::randomVector(n, rng, 1.5);
    computeAgentTerms(a.robot, d, VecJ<double>(x.head(n)), VecJ<double>(x.tail(n)));
    computeAgentTermsDerivatives(a.robot, d, x.head(n), x.tail(n), dd);
    VecX<D8> xs(2 * n);
    for (int first = 0; first < 2 * n; first += 8) {
      seedPass<8>(xs, x, first);
      computeAgentTerms(a.robot, *ref, VecJ<D8>(xs.head(n)), VecJ<D8>(xs.tail(n)));
      agentTermsAsDual<8>(a.robot, d, dd, first, *got);
      const auto check = [&](const auto& g, const auto& r, const char* what) {
        for (Eigen::Index i = 0; i < r.size(); ++i) {
          const D8& gi = g.data()[i];
          const D8& ri = r.data()[i];
          Eigen::VectorXd gv(9), rv(9);
          gv << gi.value(), gi.derivatives();
          rv << ri.value(), ri.derivatives();
          EXPECT_TRUE(test::nearRelative(gv, rv, kTol))
              << a.robot.name << ": " << what << " entry " << i << ", pass at " << first;
        }
      };
      check(got->R_E, ref->R_E, "R_E");
      check(got->p_E, ref->p_E, "p_E");
      check(got->J, ref->J, "J");
      check(got->Jdot_qdot, ref->Jdot_qdot, "Jdot qd");
      check(got->M, ref->M, "M_i");
      check(got->Cv, ref->Cv, "C_i v_i");
      check(got->g, ref->g, "g_i");
      if (n > a.m()) check(got->Binv_JT, ref->Binv_JT, "B^-1 J^T");  // n = m: not built
    }
  }
}

}  // namespace
}  // namespace cotrans
