#include "cotrans/common/dual.hpp"

#include <cmath>
#include <functional>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <Eigen/Cholesky>
#include <Eigen/LU>
#include <Eigen/QR>
#include <unsupported/Eigen/AutoDiff>

#include "../team_fixtures.hpp"
#include "../test_util.hpp"
#include "cotrans/model/coupled_jacobian.hpp"

namespace cotrans {
namespace {

constexpr int kN = 3;
using D = Dual<kN>;
using Ref = Eigen::AutoDiffScalar<Eigen::Vector3d>;

D makeDual(double v, const Eigen::Vector3d& d) {
  return D(v, d);
}
Ref makeRef(double v, const Eigen::Vector3d& d) {
  return Ref(v, d);
}

/// |a - b| <= tol (1 + |b|) for the value and every derivative.
::testing::AssertionResult same(const D& a, double v, const Eigen::Vector3d& d, double tol) {
  const double ev = std::abs(a.value() - v);
  const double ed = (a.derivatives() - d).cwiseAbs().maxCoeff();
  if (ev <= tol * (1.0 + std::abs(v)) && ed <= tol * (1.0 + d.cwiseAbs().maxCoeff()))
    return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << "value " << a.value() << " vs " << v << ", derivatives "
                                       << a.derivatives().transpose() << " vs " << d.transpose();
}
::testing::AssertionResult same(const D& a, const Ref& b, double tol) {
  return same(a, b.value(), b.derivatives(), tol);
}

class DualRandom : public ::testing::Test {
 protected:
  std::mt19937 rng{42};
  double uniform(double lo, double hi) {
    return std::uniform_real_distribution<double>(lo, hi)(rng);
  }
  Eigen::Vector3d direction() {
    return Eigen::Vector3d(uniform(-2, 2), uniform(-2, 2), uniform(-2, 2));
  }
};

// +, -, *, / between two duals, with a double on either side, unary minus, compound assignment:
// against the product and quotient rules and against Eigen's AutoDiffScalar
TEST_F(DualRandom, ArithmeticMatchesAnalyticAndAutoDiff) {
  for (int trial = 0; trial < 200; ++trial) {
    const double av = uniform(-3, 3), bv = trial % 2 ? uniform(0.2, 3) : uniform(-3, -0.2);
    const double c = uniform(-3, 3), cnz = trial % 3 ? uniform(0.1, 3) : uniform(-3, -0.1);
    const Eigen::Vector3d ad = direction(), bd = direction();
    const D a = makeDual(av, ad), b = makeDual(bv, bd);
    const Ref ra = makeRef(av, ad), rb = makeRef(bv, bd);
    const double tol = 1e-14;
    EXPECT_TRUE(same(a + b, av + bv, ad + bd, tol));
    EXPECT_TRUE(same(a - b, av - bv, ad - bd, tol));
    EXPECT_TRUE(same(a * b, av * bv, ad * bv + av * bd, tol));
    EXPECT_TRUE(same(a / b, av / bv, (ad * bv - av * bd) / (bv * bv), tol));
    EXPECT_TRUE(same(-a, -av, -ad, tol));
    EXPECT_TRUE(same(+a, av, ad, tol));
    EXPECT_TRUE(same(a + c, av + c, ad, tol));
    EXPECT_TRUE(same(c + a, c + av, ad, tol));
    EXPECT_TRUE(same(a - c, av - c, ad, tol));
    EXPECT_TRUE(same(c - a, c - av, -ad, tol));
    EXPECT_TRUE(same(a * c, av * c, c * ad, tol));
    EXPECT_TRUE(same(c * a, c * av, c * ad, tol));
    EXPECT_TRUE(same(a / cnz, av / cnz, ad / cnz, tol));
    EXPECT_TRUE(same(c / b, c / bv, -c * bd / (bv * bv), tol));
    EXPECT_TRUE(same(a + b, ra + rb, tol));
    EXPECT_TRUE(same(a - b, ra - rb, tol));
    EXPECT_TRUE(same(a * b, ra * rb, tol));
    EXPECT_TRUE(same(a / b, ra / rb, tol));
    EXPECT_TRUE(same(c / b, c / rb, tol));
    EXPECT_TRUE(same(a * c - b / cnz, ra * c - rb / cnz, tol));
    D x = a;
    x += b;
    EXPECT_TRUE(same(x, av + bv, ad + bd, tol));
    x = a;
    x -= b;
    EXPECT_TRUE(same(x, av - bv, ad - bd, tol));
    x = a;
    x *= b;
    EXPECT_TRUE(same(x, ra * rb, tol));
    x = a;
    x /= b;
    EXPECT_TRUE(same(x, ra / rb, tol));
    x = a;
    x += c;
    EXPECT_TRUE(same(x, av + c, ad, tol));
    x = a;
    x -= c;
    EXPECT_TRUE(same(x, av - c, ad, tol));
    x = a;
    x *= c;
    EXPECT_TRUE(same(x, av * c, c * ad, tol));
    x = a;
    x /= cnz;
    EXPECT_TRUE(same(x, av / cnz, ad / cnz, tol));
    x = b;
    x /= x;  // aliasing: the quotient of a number by itself is 1 with zero derivatives
    EXPECT_TRUE(same(x, 1.0, Eigen::Vector3d::Zero(), tol));
    x = a;
    x *= x;
    EXPECT_TRUE(same(x, av * av, 2.0 * av * ad, tol));
  }
}

// a constant from a double has zero derivatives; variable() seeds a unit direction
TEST(Dual, ConstantsAndVariables) {
  const D c = 2.5;
  EXPECT_EQ(c.value(), 2.5);
  EXPECT_TRUE(c.derivatives().isZero(0.0));
  const D v = D::variable(-1.0, 2);
  EXPECT_EQ(v.value(), -1.0);
  EXPECT_EQ(v.derivatives(), Eigen::Vector3d(0, 0, 1));
  EXPECT_EQ(value(v), -1.0);
  VecX<Dual<2>> xs(5);
  seedPass<2>(xs, Eigen::VectorXd::LinSpaced(5, 0.0, 4.0), 3);
  for (int k = 0; k < 5; ++k) {
    EXPECT_EQ(xs(k).value(), k);
    EXPECT_EQ(xs(k).derivatives()(0), k == 3 ? 1.0 : 0.0);
    EXPECT_EQ(xs(k).derivatives()(1), k == 4 ? 1.0 : 0.0);
  }
}

// comparisons look at the value only, with a double on either side
TEST(Dual, ComparisonsCompareValues) {
  const D a(1.0, Eigen::Vector3d(5, 5, 5)), b(2.0, Eigen::Vector3d(-5, 0, 1));
  const D a2(1.0, Eigen::Vector3d(0, 1, 2));
  EXPECT_TRUE(a < b && a <= b && b > a && b >= a && a != b && !(a == b));
  EXPECT_TRUE(a == a2 && a <= a2 && a >= a2 && !(a < a2) && !(a != a2));
  EXPECT_TRUE(a < 1.5 && 1.5 < b && a == 1.0 && 1.0 == a && a <= 1.0 && 1.0 >= a);
  EXPECT_TRUE(b > 1.5 && 2.5 > b && b != 1.0 && 1.0 != b && b >= 2.0 && 2.0 <= b);
  EXPECT_TRUE(same(min(a, b), a.value(), a.derivatives(), 0.0));
  EXPECT_TRUE(same(max(a, b), b.value(), b.derivatives(), 0.0));
  EXPECT_TRUE(same(max(b, a), b.value(), b.derivatives(), 0.0));
  EXPECT_TRUE(same(min(a, a2), a.value(), a.derivatives(), 0.0));  // ties: the first
}

struct UnaryCase {
  std::string name;
  double lo, hi;
  std::function<D(const D&)> f;
  std::function<Ref(const Ref&)> ref;  ///< empty where AutoDiffScalar has no overload
  std::function<double(double)> fv, dfv;
};

// every elementary function: f(a) = f(v) with derivatives f'(v) a.d, against the analytic
// derivative and (where Eigen has one) AutoDiffScalar
TEST_F(DualRandom, ElementaryFunctionsMatchAnalyticAndAutoDiff) {
  const std::vector<UnaryCase> cases = {
      {"sqrt", 1e-3, 9.0, [](const D& a) { return sqrt(a); },
       [](const Ref& a) { return Ref(sqrt(a)); }, [](double v) { return std::sqrt(v); },
       [](double v) { return 0.5 / std::sqrt(v); }},
      {"sin", -6.0, 6.0, [](const D& a) { return sin(a); },
       [](const Ref& a) { return Ref(sin(a)); }, [](double v) { return std::sin(v); },
       [](double v) { return std::cos(v); }},
      {"cos", -6.0, 6.0, [](const D& a) { return cos(a); },
       [](const Ref& a) { return Ref(cos(a)); }, [](double v) { return std::cos(v); },
       [](double v) { return -std::sin(v); }},
      {"tan", -1.4, 1.4, [](const D& a) { return tan(a); },
       [](const Ref& a) { return Ref(tan(a)); }, [](double v) { return std::tan(v); },
       [](double v) { return 1.0 / (std::cos(v) * std::cos(v)); }},
      {"asin", -0.99, 0.99, [](const D& a) { return asin(a); },
       [](const Ref& a) { return Ref(asin(a)); }, [](double v) { return std::asin(v); },
       [](double v) { return 1.0 / std::sqrt(1.0 - v * v); }},
      {"acos", -0.99, 0.99, [](const D& a) { return acos(a); },
       [](const Ref& a) { return Ref(acos(a)); }, [](double v) { return std::acos(v); },
       [](double v) { return -1.0 / std::sqrt(1.0 - v * v); }},
      {"atan", -5.0, 5.0, [](const D& a) { return atan(a); }, nullptr,
       [](double v) { return std::atan(v); }, [](double v) { return 1.0 / (1.0 + v * v); }},
      {"exp", -5.0, 5.0, [](const D& a) { return exp(a); },
       [](const Ref& a) { return Ref(exp(a)); }, [](double v) { return std::exp(v); },
       [](double v) { return std::exp(v); }},
      {"log", 1e-3, 50.0, [](const D& a) { return log(a); },
       [](const Ref& a) { return Ref(log(a)); }, [](double v) { return std::log(v); },
       [](double v) { return 1.0 / v; }},
      {"abs", -5.0, 5.0, [](const D& a) { return abs(a); },
       [](const Ref& a) { return Ref(abs(a)); }, [](double v) { return std::abs(v); },
       [](double v) { return v < 0.0 ? -1.0 : 1.0; }},
      {"abs2", -5.0, 5.0, [](const D& a) { return abs2(a); },
       [](const Ref& a) { return Ref(abs2(a)); }, [](double v) { return v * v; },
       [](double v) { return 2.0 * v; }},
      {"pow 2.5", 1e-2, 5.0, [](const D& a) { return pow(a, 2.5); },
       [](const Ref& a) { return Ref(pow(a, 2.5)); }, [](double v) { return std::pow(v, 2.5); },
       [](double v) { return 2.5 * std::pow(v, 1.5); }},
      {"pow -1.5", 1e-2, 5.0, [](const D& a) { return pow(a, -1.5); },
       [](const Ref& a) { return Ref(pow(a, -1.5)); }, [](double v) { return std::pow(v, -1.5); },
       [](double v) { return -1.5 * std::pow(v, -2.5); }},
  };
  for (const UnaryCase& c : cases)
    for (int trial = 0; trial < 100; ++trial) {
      const double v = uniform(c.lo, c.hi);
      const Eigen::Vector3d d = direction();
      const D r = c.f(makeDual(v, d));
      EXPECT_TRUE(same(r, c.fv(v), c.dfv(v) * d, 1e-13)) << c.name << " at " << v;
      if (c.ref) {
        EXPECT_TRUE(same(r, c.ref(makeRef(v, d)), 1e-14)) << c.name << " at " << v;
      }
    }
}

// atan2 in all four quadrants, with a double on either side; pow with a dual exponent
TEST_F(DualRandom, BinaryFunctionsMatchAnalyticAndAutoDiff) {
  for (int trial = 0; trial < 200; ++trial) {
    const double yv = uniform(-3, 3), xv = uniform(-3, 3);
    const Eigen::Vector3d yd = direction(), xd = direction();
    const double r2 = xv * xv + yv * yv;
    const D y = makeDual(yv, yd), x = makeDual(xv, xd);
    EXPECT_TRUE(same(atan2(y, x), std::atan2(yv, xv), (xv * yd - yv * xd) / r2, 1e-13));
    EXPECT_TRUE(same(atan2(y, x), Ref(atan2(makeRef(yv, yd), makeRef(xv, xd))), 1e-14));
    EXPECT_TRUE(same(atan2(y, xv), std::atan2(yv, xv), xv * yd / r2, 1e-13));
    EXPECT_TRUE(same(atan2(yv, x), std::atan2(yv, xv), -yv * xd / r2, 1e-13));
    const double av = uniform(0.1, 4), bv = uniform(-2, 2);
    const D a = makeDual(av, xd), b = makeDual(bv, yd);
    const double ab = std::pow(av, bv);
    EXPECT_TRUE(same(pow(a, b), ab, bv * ab / av * xd + ab * std::log(av) * yd, 1e-13));
  }
}

// Eigen treats Dual as a scalar: mixed double expressions, products, LLT, Householder QR,
// triangular solves and LU determinants agree with the same code on AutoDiffScalar
TEST_F(DualRandom, EigenDecompositionsMatchAutoDiff) {
  using MatD4 = Eigen::Matrix<D, Eigen::Dynamic, Eigen::Dynamic, 0, 6, 6>;
  using MatR4 = Eigen::Matrix<Ref, Eigen::Dynamic, Eigen::Dynamic, 0, 6, 6>;
  for (int trial = 0; trial < 20; ++trial) {
    const int n = 4;
    MatD4 A(n, n);
    MatR4 Ar(n, n);
    for (int r = 0; r < n; ++r)
      for (int c = 0; c < n; ++c) {
        const double v = uniform(-1, 1);
        const Eigen::Vector3d d = direction();
        A(r, c) = makeDual(v, d);
        Ar(r, c) = makeRef(v, d);
      }
    auto check = [&](const MatD4& a, const MatR4& b, const char* what) {
      ASSERT_EQ(a.rows(), b.rows());
      ASSERT_EQ(a.cols(), b.cols());
      for (int r = 0; r < a.rows(); ++r)
        for (int c = 0; c < a.cols(); ++c) EXPECT_TRUE(same(a(r, c), b(r, c), 1e-11)) << what;
    };
    const Eigen::MatrixXd W = Eigen::MatrixXd::Random(n, n);
    check(MatD4(A * A.transpose()), MatR4(Ar * Ar.transpose()), "product");
    check(MatD4(W * A), MatR4(W.cast<Ref>() * Ar), "double * dual");
    check(MatD4(A * W), MatR4(Ar * W.cast<Ref>()), "dual * double");
    check(MatD4(A * 2.0 - A.cwiseProduct(W)), MatR4(Ar * 2.0 - Ar.cwiseProduct(W.cast<Ref>())),
          "mixed coefficient-wise");
    const MatD4 S = A * A.transpose() + MatD4::Identity(n, n);
    const MatR4 Sr = Ar * Ar.transpose() + MatR4::Identity(n, n);
    check(MatD4(S.llt().solve(A)), MatR4(Sr.llt().solve(Ar)), "LLT");
    check(MatD4(A.householderQr().solve(S)), MatR4(Ar.householderQr().solve(Sr)), "QR");
    check(MatD4(A.triangularView<Eigen::Lower>().solve(S)),
          MatR4(Ar.triangularView<Eigen::Lower>().solve(Sr)), "triangular");
    const D det = A.determinant();
    EXPECT_TRUE(same(det, Ref(Ar.determinant()), 1e-11)) << "determinant";
    EXPECT_TRUE(same(A.col(0).norm(), Ref(Ar.col(0).norm()), 1e-13)) << "norm";
  }
}

// the Jacobian of f~ by Dual<8> passes (the paper agent's nx = 8 in one pass; the aerial
// manipulator's nx = 18 in 8 + 8 + 2, a ragged last pass) against one dynamic-size AD pass over
// all directions. Each N instantiates the whole model again, so only the one AgentOcp uses.
TEST(Dual, CoupledDynamicsJacobianEqualsFullAD) {
  std::vector<CoupledAgentModel> agents = test::paperTeam().agents;
  const test::AerialTeam at = test::makeAerialTeam();
  agents.push_back(at.agents[0]);
  std::mt19937 rng(5);
  for (const CoupledAgentModel& a : agents) {
    auto ad = std::make_unique<CoupledAgentDataTpl<AD>>(a);
    auto d8 = std::make_unique<CoupledAgentDataTpl<Dual<8>>>(a);
    for (int trial = 0; trial < 3; ++trial) {
      VecX<double> x(a.nx());
      x.head(a.nq()) = test::randomConfiguration(a.robot, rng, 2.0, 0.1);
      x.tail(a.nq()) = test::randomVector(a.nq(), rng);
      const VecT<double> u = test::randomVector(a.m(), rng, 5.0).head(a.m());
      VecX<double> f_ref, f8;
      MatD A_ref, B_ref, A8, B8;
      coupledDynamicsDerivatives(a, *ad, x, u, f_ref, A_ref, B_ref);
      coupledDynamicsJacobian(a, *d8, x, u, f8, A8, B8);
      const double scale = 1.0 + A_ref.cwiseAbs().maxCoeff() + B_ref.cwiseAbs().maxCoeff();
      EXPECT_LT((f8 - f_ref).cwiseAbs().maxCoeff(), 1e-12 * (1.0 + f_ref.cwiseAbs().maxCoeff()));
      EXPECT_LT((A8 - A_ref).cwiseAbs().maxCoeff(), 1e-12 * scale) << a.robot.name;
      EXPECT_LT((B8 - B_ref).cwiseAbs().maxCoeff(), 1e-12 * scale) << a.robot.name;
    }
  }
}

}  // namespace
}  // namespace cotrans
