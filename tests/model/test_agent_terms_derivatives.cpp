#include "cotrans/model/agent_terms_derivatives.hpp"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <functional>
#include <memory>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include <gtest/gtest.h>

#include "../alloc_counter.hpp"
#include "../team_fixtures.hpp"
#include "../test_util.hpp"
#include "cotrans/common/dual.hpp"
#include "cotrans/model/robot_algorithms.hpp"

namespace cotrans {
namespace {

using D8 = Dual<8>;

// tests/team_fixtures.hpp's 6-joint chain, with the prismatic joint at the base (0) and in
// mid-chain (3), where it moves with revolute parents and has Coriolis terms of its own
using test::sixJointArm;

std::vector<RobotModel> testRobots() {
  return {test::paperTeam().team.robots[0],
          makeFloatingBaseManipulator("aerial", defaultAerialManipulatorParams()),
          sixJointArm(0),
          sixJointArm(3),
          test::underwaterManipulator(),
          test::withBuoyancy(sixJointArm(3))};
}

double der(const D8& s, int t) {
  return s.derivatives()(t);
}

// direction t of a Dual<8> pass is q_j (j < n) or qd_{j - n}; the derivatives computeAgentTerms
// gives in it go into the same fields of ref
void storeDirection(const RobotDataTpl<D8>& a, int n, int m, int dir, int t,
                    AgentTermsDerivatives& ref, AgentTermsDerivatives& zero_qd) {
  const bool in_q = dir < n;
  const int j = in_q ? dir : dir - n;
  const auto js = static_cast<std::size_t>(j);
  AgentTermsDerivatives& z = in_q ? ref : zero_qd;  // what must not depend on qd
  for (int r = 0; r < n; ++r) {
    (in_q ? ref.dh_dq : ref.dh_dqd)(r, j) = der(a.h(r), t);
    z.dg_q_dq(r, j) = der(a.g_q(r), t);
    for (int c = 0; c < n; ++c) z.dB_dq[js](r, c) = der(a.B(r, c), t);
    for (int c = 0; c < m; ++c) z.dBinv_JT_dq[js](r, c) = der(a.Binv_JT(r, c), t);
  }
  for (int r = 0; r < m; ++r) {
    (in_q ? ref.dJdot_qdot_dq : ref.dJdot_qdot_dqd)(r, j) = der(a.Jdot_qdot(r), t);
    (in_q ? ref.dCv_dq : ref.dCv_dqd)(r, j) = der(a.Cv(r), t);
    z.dg_dq(r, j) = der(a.g(r), t);
    for (int c = 0; c < n; ++c) z.dJ_dq[js](r, c) = der(a.J(r, c), t);
    for (int c = 0; c < m; ++c) z.dM_dq[js](r, c) = der(a.M(r, c), t);
  }
}

// the reference: computeAgentTerms in Dual<8>, ceil(2n / 8) passes over the directions [q; qd];
// zero_qd gets what must vanish (the derivatives of g_q, B, J, M, g with respect to qd)
void dualDerivatives(const RobotModel& robot, const VecJ<double>& q, const VecJ<double>& qd,
                     AgentTermsDerivatives& ref, AgentTermsDerivatives& zero_qd) {
  const int n = robot.nq();
  const int m = robot.m();
  auto a = std::make_unique<RobotDataTpl<D8>>(robot);
  VecX<double> x(2 * n);
  x << q, qd;
  VecX<D8> xs(2 * n);
  for (int first = 0; first < 2 * n; first += 8) {
    seedPass<8>(xs, x, first);
    computeAgentTerms(robot, *a, VecJ<D8>(xs.head(n)), VecJ<D8>(xs.tail(n)));
    for (int t = 0; t < std::min(8, 2 * n - first); ++t)
      storeDirection(*a, n, m, first + t, t, ref, zero_qd);
  }
}

// |a - b| <= tol (1 + max |b|) entry by entry: rounding errors of a matrix expression scale with
// its largest entries, not with each entry (near a singular J, M_i reaches 1e3 to 1e4 and an
// entry that is zero in exact arithmetic carries 1e-9 of rounding on both sides)
::testing::AssertionResult nearInScale(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b,
                                       double tol) {
  if (a.rows() != b.rows() || a.cols() != b.cols())
    return ::testing::AssertionFailure() << "size mismatch";
  const double scale = 1.0 + b.cwiseAbs().maxCoeff();
  const double err = (a - b).cwiseAbs().maxCoeff();
  if (err <= tol * scale) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << "max |a - b| " << err << ", 1 + max |b| " << scale;
}

// the largest errors so far: |a - b| / (1 + max |b|) and entry by entry |a - b| / (1 + |b|)
struct Worst {
  double in_scale = 0.0;
  double per_entry = 0.0;
  void add(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
    const Eigen::ArrayXXd e = (a - b).array().abs();
    in_scale = std::max(in_scale, e.maxCoeff() / (1.0 + b.cwiseAbs().maxCoeff()));
    per_entry = std::max(per_entry, (e / (1.0 + b.array().abs())).maxCoeff());
  }
};

// every field of got against ref: nearInScale, field by field
void expectNear(const RobotModel& robot, const AgentTermsDerivatives& got,
                const AgentTermsDerivatives& ref, double tol, Worst& worst) {
  const auto check = [&](const auto& a, const auto& b, const char* what) {
    const Eigen::MatrixXd ea = a, eb = b;
    worst.add(ea, eb);
    EXPECT_TRUE(nearInScale(ea, eb, tol)) << robot.name << ": " << what;
  };
  check(got.dg_q_dq, ref.dg_q_dq, "dg_q/dq");
  check(got.dh_dq, ref.dh_dq, "dh/dq");
  check(got.dh_dqd, ref.dh_dqd, "dh/dqd");
  check(got.dJdot_qdot_dq, ref.dJdot_qdot_dq, "d(Jdot qd)/dq");
  check(got.dJdot_qdot_dqd, ref.dJdot_qdot_dqd, "d(Jdot qd)/dqd");
  check(got.dCv_dq, ref.dCv_dq, "dCv/dq");
  check(got.dCv_dqd, ref.dCv_dqd, "dCv/dqd");
  check(got.dg_dq, ref.dg_dq, "dg/dq");
  for (int j = 0; j < robot.nq(); ++j) {
    const auto js = static_cast<std::size_t>(j);
    check(got.dB_dq[js], ref.dB_dq[js], "dB/dq_j");
    check(got.dJ_dq[js], ref.dJ_dq[js], "dJ/dq_j");
    check(got.dM_dq[js], ref.dM_dq[js], "dM/dq_j");
    if (robot.nq() > robot.m())  // n = m: not computed (no null-space controller)
      check(got.dBinv_JT_dq[js], ref.dBinv_JT_dq[js], "d(B^-1 J^T)/dq_j");
  }
}

// the derivatives with respect to qd that must vanish do (exactly: no term of them depends on qd)
void expectIndependentOfQd(const RobotModel& robot, const AgentTermsDerivatives& z) {
  EXPECT_EQ(z.dg_q_dq.cwiseAbs().maxCoeff(), 0.0) << robot.name;
  EXPECT_EQ(z.dg_dq.cwiseAbs().maxCoeff(), 0.0) << robot.name;
  for (int j = 0; j < robot.nq(); ++j) {
    const auto js = static_cast<std::size_t>(j);
    EXPECT_EQ(z.dB_dq[js].cwiseAbs().maxCoeff(), 0.0) << robot.name;
    EXPECT_EQ(z.dJ_dq[js].cwiseAbs().maxCoeff(), 0.0) << robot.name;
    EXPECT_EQ(z.dM_dq[js].cwiseAbs().maxCoeff(), 0.0) << robot.name;
    EXPECT_EQ(z.dBinv_JT_dq[js].cwiseAbs().maxCoeff(), 0.0) << robot.name;
  }
}

// 1e-10 in scale (nearInScale): both sides are exact first derivatives computed in double by
// different sequences of operations, so they differ by rounding only (the largest seen is
// printed: a few 1e-12 in scale); an error in a formula shows as 1e-3 or more at these random
// states.
constexpr double kTolAgainstDual = 1e-10;

void checkAgainstDual(const RobotModel& robot, unsigned seed) {
  std::mt19937 rng(seed);
  RobotData d(robot);
  AgentTermsDerivatives got(robot), ref(robot), zero_qd(robot);
  Worst worst;
  for (int t = 0; t < 6; ++t) {
    const VecJ<double> q = test::randomConfiguration(robot, rng);
    VecJ<double> qd = test::randomVector(robot.nq(), rng, 1.5);
    if (t == 0) qd.setZero();  // at rest too (CONTRIBUTING, "Derivatives": where AD once failed)
    computeAgentTerms(robot, d, q, qd);
    computeAgentTermsDerivatives(robot, d, q, qd, got);
    dualDerivatives(robot, q, qd, ref, zero_qd);
    expectNear(robot, got, ref, kTolAgainstDual, worst);
    expectIndependentOfQd(robot, zero_qd);
  }
  std::printf("[ max err  ] %s: %.3g in scale, %.3g entry by entry\n", robot.name.c_str(),
              worst.in_scale, worst.per_entry);
}

TEST(AgentTermsDerivatives, MatchDual8OnThePaperRobot) {
  checkAgainstDual(testRobots()[0], 11);
}

TEST(AgentTermsDerivatives, MatchDual8OnTheAerialManipulator) {
  checkAgainstDual(testRobots()[1], 12);
}

TEST(AgentTermsDerivatives, MatchDual8OnASixJointArmWithAPrismaticJoint) {
  const std::vector<RobotModel> rs = testRobots();
  checkAgainstDual(rs[2], 13);
  checkAgainstDual(rs[3], 14);
}

// buoyancy (docs/model.md, "Buoyancy"): a negative point mass at the centre of buoyancy in g_q
TEST(AgentTermsDerivatives, MatchDual8WithBuoyancy) {
  const std::vector<RobotModel> rs = testRobots();
  checkAgainstDual(rs[4], 15);
  checkAgainstDual(rs[5], 16);
}

// the spatial recursion the derivatives differentiate gives computeAgentTerms' own values:
// S_k . F_k = h_k and S_k . Fg_k = g_q,k
TEST(AgentTermsDerivatives, SpatialRecursionReproducesTheBiasAndGravityTorques) {
  std::mt19937 rng(5);
  for (const RobotModel& robot : testRobots()) {
    RobotData d(robot);
    AgentTermsDerivatives out(robot);
    const VecJ<double> q = test::randomConfiguration(robot, rng);
    const VecJ<double> qd = test::randomVector(robot.nq(), rng, 1.5);
    computeAgentTerms(robot, d, q, qd);
    computeAgentTermsDerivatives(robot, d, q, qd, out);
    VecJ<double> h(robot.nq()), g(robot.nq());
    for (int k = 0; k < robot.nq(); ++k) {
      h(k) = out.w.S[k].dot(out.w.F[k]);
      g(k) = out.w.Fg[k].dot(out.w.S[k]);
    }
    EXPECT_TRUE(test::nearRelative(h, d.h, 1e-12)) << robot.name;
    EXPECT_TRUE(test::nearRelative(g, d.g_q, 1e-12)) << robot.name;
  }
}

// the terms at x = [q; qd] stacked: h, g_q, Jdot qd, Cv, g, M, B, J (column-major)
Eigen::VectorXd stackedTerms(const RobotModel& robot, const VecX<double>& x) {
  const int n = robot.nq();
  const int m = robot.m();
  RobotData d(robot);
  computeAgentTerms(robot, d, VecJ<double>(x.head(n)), VecJ<double>(x.tail(n)));
  Eigen::VectorXd out(2 * n + 3 * m + m * m + n * n + m * n);
  out << d.h, d.g_q, d.Jdot_qdot, d.Cv, d.g, d.M.reshaped(), d.B.reshaped(), d.J.reshaped();
  return out;
}

// the same stacking of the analytic derivatives: column j < n is d/dq_j, else d/dqd_{j-n}
Eigen::MatrixXd stackedDerivatives(const RobotModel& robot, const AgentTermsDerivatives& a) {
  const int n = robot.nq();
  const int m = robot.m();
  Eigen::MatrixXd out = Eigen::MatrixXd::Zero(2 * n + 3 * m + m * m + n * n + m * n, 2 * n);
  out.block(0, 0, n, n) = a.dh_dq;
  out.block(0, n, n, n) = a.dh_dqd;
  out.block(n, 0, n, n) = a.dg_q_dq;
  out.block(2 * n, 0, m, n) = a.dJdot_qdot_dq;
  out.block(2 * n, n, m, n) = a.dJdot_qdot_dqd;
  out.block(2 * n + m, 0, m, n) = a.dCv_dq;
  out.block(2 * n + m, n, m, n) = a.dCv_dqd;
  out.block(2 * n + 2 * m, 0, m, n) = a.dg_dq;
  const int r0 = 2 * n + 3 * m;
  for (int j = 0; j < n; ++j) {
    const auto js = static_cast<std::size_t>(j);
    out.block(r0, j, m * m, 1) = a.dM_dq[js].reshaped();
    out.block(r0 + m * m, j, n * n, 1) = a.dB_dq[js].reshaped();
    out.block(r0 + m * m + n * n, j, m * n, 1) = a.dJ_dq[js].reshaped();
  }
  return out;
}

// the row counts of stackedTerms' blocks, with their names
std::vector<std::pair<const char*, int>> stackedBlocks(const RobotModel& robot) {
  const int n = robot.nq();
  const int m = robot.m();
  return {{"h", n}, {"g_q", n},   {"Jdot qd", m}, {"Cv", m},
          {"g", m}, {"M", m * m}, {"B", n * n},   {"J", m * n}};
}

// a second oracle, independent of AD: central differences (h = 1e-6: truncation about 1e-12,
// rounding about 1e-10 times the block's scale, more where M_i is large near a singular J), so
// 1e-6 in scale (nearInScale), block by block
TEST(AgentTermsDerivatives, AgreeWithCentralFiniteDifferences) {
  std::mt19937 rng(7);
  for (const RobotModel& robot : testRobots()) {
    const int n = robot.nq();
    RobotData d(robot);
    AgentTermsDerivatives out(robot);
    for (int t = 0; t < 2; ++t) {
      VecX<double> x(2 * n);
      x << test::randomConfiguration(robot, rng), test::randomVector(n, rng, 1.5);
      if (t == 0) x.tail(n).setZero();  // at rest, then moving
      computeAgentTerms(robot, d, VecJ<double>(x.head(n)), VecJ<double>(x.tail(n)));
      computeAgentTermsDerivatives(robot, d, x.head(n), x.tail(n), out);
      const std::function<Eigen::VectorXd(const VecX<double>&)> f =
          [&robot](const VecX<double>& y) { return stackedTerms(robot, y); };
      const Eigen::MatrixXd fd = test::finiteDifference(f, x);
      const Eigen::MatrixXd an = stackedDerivatives(robot, out);
      int row = 0;
      for (const auto& [name, rows] : stackedBlocks(robot)) {
        EXPECT_TRUE(nearInScale(an.middleRows(row, rows), fd.middleRows(row, rows), 1e-6))
            << robot.name << ": " << name;
        row += rows;
      }
    }
  }
}

TEST(AgentTermsDerivatives, DoNotAllocate) {
  std::mt19937 rng(3);
  for (const RobotModel& robot : testRobots()) {
    RobotData d(robot);
    AgentTermsDerivatives out(robot);
    const VecJ<double> q = test::randomConfiguration(robot, rng);
    const VecJ<double> qd = test::randomVector(robot.nq(), rng);
    computeAgentTerms(robot, d, q, qd);
    computeAgentTermsDerivatives(robot, d, q, qd, out);  // warm-up
    long count = 0;
    {
      const test::CountAllocations guard;
      computeAgentTermsDerivatives(robot, d, q, qd, out);
      count = guard.count();
    }
    EXPECT_EQ(count, 0) << robot.name;
  }
}

}  // namespace
}  // namespace cotrans
