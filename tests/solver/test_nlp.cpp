// The Nlp helpers: the elastic (exact-penalty) form of an NLP with soft rows and bounds
// (ElasticNlp), its derivatives against finite differences and its point maps, and
// splitViolation.
#include "cotrans/solver/nlp.hpp"

#include <cmath>
#include <limits>
#include <vector>

#include <gtest/gtest.h>

#include "../test_util.hpp"

namespace cotrans {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// min (w0 - 1)^2 + w1^2 + w0 w2  s.t.  w0^2 + w1 >= 1 (soft), w0 - w1 w2 = 0.3 (hard),
// w2 in [-1, 0.5] (soft), w1 <= 2 (hard), w0 free
class Small final : public Nlp {
 public:
  int numVariables() const override { return 3; }
  int numConstraints() const override { return 2; }
  void bounds(Eigen::VectorXd& wl, Eigen::VectorXd& wh, Eigen::VectorXd& gl,
              Eigen::VectorXd& gh) const override {
    wl.resize(3);
    wh.resize(3);
    wl << -kInf, -kInf, -1.0;
    wh << kInf, 2.0, 0.5;
    gl.resize(2);
    gh.resize(2);
    gl << 1.0, 0.3;
    gh << kInf, 0.3;
  }
  void jacobianStructure(std::vector<int>& r, std::vector<int>& c) const override {
    r = {0, 0, 1, 1, 1};
    c = {0, 1, 0, 1, 2};
  }
  double objective(const Eigen::VectorXd& w) override {
    return (w(0) - 1.0) * (w(0) - 1.0) + w(1) * w(1) + w(0) * w(2);
  }
  void objectiveGradient(const Eigen::VectorXd& w, Eigen::VectorXd& g) override {
    g.resize(3);
    g << 2.0 * (w(0) - 1.0) + w(2), 2.0 * w(1), w(0);
  }
  void constraints(const Eigen::VectorXd& w, Eigen::VectorXd& g) override {
    g.resize(2);
    g << w(0) * w(0) + w(1), w(0) - w(1) * w(2);
  }
  void jacobianValues(const Eigen::VectorXd& w, Eigen::VectorXd& v) override {
    v.resize(5);
    v << 2.0 * w(0), 1.0, 1.0, -w(2), -w(1);
  }
  bool softPenalties(Eigen::VectorXd& rho_g, Eigen::VectorXd& rho_w) const override {
    rho_g.resize(2);
    rho_w.resize(3);
    rho_g << 7.0, 0.0;
    rho_w << 3.0, 0.0, 5.0;  // w0 has no bound: nothing to soften
    return true;
  }
};

TEST(ElasticNlp, AddsTwoSlacksPerSoftRowAndBoundWithTheirPenalties) {
  Small base;
  ElasticNlp e(base);
  ASSERT_TRUE(e.anySoft());
  EXPECT_EQ(e.numVariables(), 3 + 2 * 2);  // row 0 and the bounds of w2
  EXPECT_EQ(e.numConstraints(), 2 + 1);    // w2 - p + n in [-1, 0.5]
  Eigen::VectorXd wl, wh, gl, gh;
  e.bounds(wl, wh, gl, gh);
  EXPECT_EQ(wl(2), -kInf);  // the softened bound moved to its row
  EXPECT_EQ(wh(2), kInf);
  EXPECT_EQ(wh(1), 2.0);  // a hard bound stays
  EXPECT_EQ(gl(2), -1.0);
  EXPECT_EQ(gh(2), 0.5);
  for (int i = 3; i < 7; ++i) {
    EXPECT_EQ(wl(i), 0.0);
    EXPECT_EQ(wh(i), kInf);
  }
  // w = (0.2, 0.1, 0.9): row 0 violated by 1 - 0.14 = 0.86, the bound of w2 by 0.4
  Eigen::VectorXd wb(3);
  wb << 0.2, 0.1, 0.9;
  NlpPoint b;
  b.w = wb;
  const NlpPoint lifted = e.lift(b);
  EXPECT_NEAR(lifted.w(3), 0.0, 1e-15);   // p of row 0 (above g_hi: none)
  EXPECT_NEAR(lifted.w(4), 0.86, 1e-12);  // n of row 0
  EXPECT_NEAR(lifted.w(5), 0.4, 1e-12);   // p of the bound of w2
  EXPECT_NEAR(lifted.w(6), 0.0, 1e-15);
  Eigen::VectorXd g;
  e.constraints(lifted.w, g);
  EXPECT_NEAR(g(0), 1.0, 1e-12);  // on its bound
  EXPECT_NEAR(g(2), 0.5, 1e-12);
  EXPECT_NEAR(e.objective(lifted.w), base.objective(wb) + 7.0 * 0.86 + 5.0 * 0.4, 1e-12);
  const NlpPoint back = e.project(lifted);
  EXPECT_EQ(back.w, wb);
}

// lift's duals: none from a base point without them (a cold start stays cold); from one with
// them, the base multipliers kept, a softened bound's moved to its row, and the elastic
// variables' bound duals from stationarity, rho - lambda (p) and rho + lambda (n), floored at
// 1e-3 rho to stay interior.
TEST(ElasticNlp, LiftGivesTheElasticDualsFromStationarity) {
  Small base;
  ElasticNlp e(base);
  NlpPoint b;
  b.w = Eigen::Vector3d(0.2, 0.1, 0.9);
  const NlpPoint cold = e.lift(b);
  EXPECT_EQ(cold.lambda_g.size(), 0);
  EXPECT_EQ(cold.z_lo.size(), 0);
  EXPECT_EQ(cold.z_hi.size(), 0);
  b.lambda_g = Eigen::Vector2d(-2.5, 0.7);  // row 0 active at its lower bound
  b.z_lo = Eigen::Vector3d(0.0, 0.0, 0.0);
  b.z_hi = Eigen::Vector3d(0.0, 0.3, 9.0);  // w2 at its upper bound, with a dual above rho
  const NlpPoint w = e.lift(b);
  ASSERT_EQ(w.lambda_g.size(), 3);
  ASSERT_EQ(w.z_lo.size(), 7);
  EXPECT_EQ(w.lambda_g(0), -2.5);
  EXPECT_EQ(w.lambda_g(1), 0.7);
  EXPECT_EQ(w.lambda_g(2), 9.0);              // the bound's dual on its row
  EXPECT_EQ(w.z_hi(1), 0.3);                  // a hard bound's dual kept
  EXPECT_EQ(w.z_hi(2), 0.0);                  // the softened bound has none left
  EXPECT_NEAR(w.z_lo(3), 7.0 + 2.5, 1e-15);   // p of row 0: rho - lambda
  EXPECT_NEAR(w.z_lo(4), 7.0 - 2.5, 1e-15);   // n of row 0: rho + lambda
  EXPECT_NEAR(w.z_lo(5), 5.0 * 1e-3, 1e-15);  // p of w2's bound: rho - 9 < 0, floored
  EXPECT_NEAR(w.z_lo(6), 5.0 + 9.0, 1e-15);
  for (int c = 3; c < 7; ++c) EXPECT_EQ(w.z_hi(c), 0.0);
}

TEST(ElasticNlp, DerivativesMatchFiniteDifferences) {
  Small base;
  ElasticNlp e(base);
  Eigen::VectorXd w(7);
  w << 0.3, -0.4, 0.7, 0.2, 0.5, 0.1, 0.9;
  Eigen::VectorXd grad;
  e.objectiveGradient(w, grad);
  const Eigen::MatrixXd fd_grad = test::finiteDifference<Eigen::VectorXd>(
      [&](const Eigen::VectorXd& x) {
        Eigen::VectorXd f(1);
        f(0) = e.objective(x);
        return f;
      },
      w);
  EXPECT_TRUE(test::nearRelative(grad, fd_grad.transpose(), 1e-6));
  std::vector<int> r, c;
  e.jacobianStructure(r, c);
  Eigen::VectorXd v;
  e.jacobianValues(w, v);
  ASSERT_EQ(v.size(), static_cast<Eigen::Index>(r.size()));
  Eigen::MatrixXd J = Eigen::MatrixXd::Zero(e.numConstraints(), e.numVariables());
  for (std::size_t k = 0; k < r.size(); ++k) J(r[k], c[k]) += v(static_cast<Eigen::Index>(k));
  const Eigen::MatrixXd fd = test::finiteDifference<Eigen::VectorXd>(
      [&](const Eigen::VectorXd& x) {
        Eigen::VectorXd g;
        e.constraints(x, g);
        return g;
      },
      w);
  EXPECT_TRUE(test::nearRelative(J, fd, 1e-6)) << J << "\n\n" << fd;
}

TEST(SplitViolation, SeparatesTheSoftenedRowsAndBounds) {
  Small base;
  Eigen::VectorXd wl, wh, gl, gh, g, rho_g, rho_w;
  base.bounds(wl, wh, gl, gh);
  base.softPenalties(rho_g, rho_w);
  Eigen::VectorXd w(3);
  w << 0.2, 2.5, 0.9;      // w1 above its hard bound by 0.5, w2 above its soft one by 0.4
  base.constraints(w, g);  // row 0: 2.54 >= 1 holds; row 1: 0.2 - 2.25 = -2.05, 2.35 off 0.3
  double hard = 0.0, soft = 0.0;
  splitViolation(w, g, wl, wh, gl, gh, rho_g, rho_w, hard, soft);
  EXPECT_NEAR(hard, 2.35, 1e-12);
  EXPECT_NEAR(soft, 0.4, 1e-12);
  splitViolation(w, g, wl, wh, gl, gh, Eigen::VectorXd(), Eigen::VectorXd(), hard, soft);
  EXPECT_NEAR(hard, 2.35, 1e-12);
  EXPECT_EQ(soft, 0.0);
}

}  // namespace
}  // namespace cotrans
