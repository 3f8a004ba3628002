#include "cotrans/model/constraints.hpp"

#include <memory>

#include <gtest/gtest.h>

#include "../team_fixtures.hpp"
#include "../test_util.hpp"

namespace cotrans {
namespace {

// Independent reference: min over x in ellipsoid A of (x-b)^T Sb^-1 (x-b), a trust-region
// subproblem solved through the secular equation.
double minQuadraticOverEllipsoid(const Eigen::Vector3d& a, const Eigen::Matrix3d& Sa,
                                 const Eigen::Vector3d& b, const Eigen::Matrix3d& Sb) {
  const Eigen::Matrix3d L = Eigen::LLT<Eigen::Matrix3d>(Sa).matrixL();  // x = a + L z, |z| <= 1
  const Eigen::Matrix3d Sbi = Sb.inverse();
  const Eigen::Matrix3d Q = L.transpose() * Sbi * L;
  const Eigen::Vector3d g = L.transpose() * Sbi * (a - b);
  auto value = [&](const Eigen::Vector3d& z) {
    const Eigen::Vector3d x = a + L * z;
    return (x - b).dot(Sbi * (x - b));
  };
  const Eigen::Vector3d z0 = -Q.ldlt().solve(g);
  if (z0.norm() <= 1.0) return value(z0);
  double lo = 0.0, hi = 1.0;
  auto zOf = [&](double mu) {
    return Eigen::Vector3d(-(Q + mu * Eigen::Matrix3d::Identity()).ldlt().solve(g));
  };
  while (zOf(hi).norm() > 1.0) hi *= 2.0;
  for (int it = 0; it < 200; ++it) {
    const double mid = 0.5 * (lo + hi);
    (zOf(mid).norm() > 1.0 ? lo : hi) = mid;
  }
  return value(zOf(hi));
}

// scale s* at which s A and s B (about their centres) touch, by bisection on the reference
double touchingScale(const WorldEllipsoid<double>& A, const WorldEllipsoid<double>& B) {
  double lo = 1e-3, hi = 1e3;
  for (int it = 0; it < 200; ++it) {
    const double s = std::sqrt(lo * hi);
    const double v = minQuadraticOverEllipsoid(A.c, s * s * A.Sigma, B.c, s * s * B.Sigma);
    (v > 1.0 ? lo : hi) = s;
  }
  return std::sqrt(lo * hi);
}

WorldEllipsoid<double> randomEllipsoid(std::mt19937& rng, double spread) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  WorldEllipsoid<double> e;
  e.c = Eigen::Vector3d(u(rng), u(rng), u(rng)) * spread;
  const Eigen::Vector3d axes = Eigen::Vector3d(1.2 + u(rng), 1.2 + u(rng), 1.2 + u(rng)) * 0.3;
  const Eigen::Matrix3d R =
      rotationFromEulerXYZ<double>(Vec3<double>(3 * u(rng), u(rng), 3 * u(rng)));
  e.Sigma = R * axes.cwiseProduct(axes).asDiagonal() * R.transpose();
  return e;
}

TEST(Constraints, SphereSeparationIsScaledDistance) {
  WorldEllipsoid<double> A{Eigen::Vector3d(0, 0, 0), Eigen::Matrix3d::Identity() * 0.25};
  WorldEllipsoid<double> B{Eigen::Vector3d(1.0, 1.0, 0.5), Eigen::Matrix3d::Identity() * 0.04};
  const double d = B.c.norm();
  EXPECT_NEAR(ellipsoidSeparation<double>(A, B), (d - 0.5 - 0.2) / 0.7, 1e-12);
}

TEST(Constraints, EllipsoidSeparationMatchesAnIndependentTouchingScale) {
  std::mt19937 rng(41);
  int apart = 0, overlapping = 0;
  for (int t = 0; t < 200; ++t) {
    const WorldEllipsoid<double> A = randomEllipsoid(rng, 0.8);
    const WorldEllipsoid<double> B = randomEllipsoid(rng, 0.8);
    const double sigma = ellipsoidSeparation<double>(A, B);
    const double s_ref = touchingScale(A, B);
    EXPECT_NEAR(sigma + 1.0, s_ref, 1e-7 * s_ref);
    (sigma > 0 ? apart : overlapping)++;
    // symmetric in its arguments
    EXPECT_NEAR(ellipsoidSeparation<double>(B, A), sigma, 1e-9);
  }
  EXPECT_GT(apart, 20);
  EXPECT_GT(overlapping, 20);
}

// lambda* is the maximizer of the concave F(lambda) = lambda (1 - lambda) d^T S(lambda)^-1 d:
// checked against a golden-section search that uses only values of F, on well and badly
// conditioned pairs (spheres, needles, discs, nearly aligned thin discs; apart and overlapping).
TEST(Constraints, SeparationLambdaMaximizesF) {
  auto F = [](const Eigen::Vector3d& d, const Eigen::Matrix3d& Sa, const Eigen::Matrix3d& Sb,
              double l) {
    const Eigen::Matrix3d S = l * Sa + (1.0 - l) * Sb;
    return l * (1.0 - l) * d.dot(S.ldlt().solve(d));
  };
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int t = 0; t < 400; ++t) {
    WorldEllipsoid<double> A = randomEllipsoid(rng, 0.8), B = randomEllipsoid(rng, 0.8);
    if (t % 4 == 1) {  // a needle against a disc, axes 1e-2 to 1
      const Eigen::Matrix3d R =
          rotationFromEulerXYZ<double>(Vec3<double>(3 * u(rng), u(rng), 3 * u(rng)));
      A.Sigma = R * Eigen::Vector3d(1.0, 1e-4, 1e-4).asDiagonal() * R.transpose();
      B.Sigma = Eigen::Vector3d(1.0, 1.0, 1e-4).asDiagonal();
    } else if (t % 4 == 3) {  // nearly aligned thin discs, axes 1e-3 to 1: S(lambda) nearly
                              // singular for every lambda (the polynomial form cancels)
      const Eigen::Matrix3d R =
          rotationFromEulerXYZ<double>(Vec3<double>(1e-3 * u(rng), 1e-3 * u(rng), 3 * u(rng)));
      A.Sigma = R * Eigen::Vector3d(1.0, 0.5, 1e-6).asDiagonal() * R.transpose();
      B.Sigma = Eigen::Vector3d(0.3, 1.0, 2e-6).asDiagonal();
    } else if (t % 4 == 2) {  // spheres: S(lambda) is a multiple of the identity
      A.Sigma = Eigen::Matrix3d::Identity() * (0.1 + 0.05 * u(rng));
      B.Sigma = Eigen::Matrix3d::Identity() * (0.3 + 0.1 * u(rng));
    }
    const Eigen::Vector3d d = B.c - A.c;
    const double lam = ellipsoidSeparationLambda(d, A.Sigma, B.Sigma);
    double lo = 0.0, hi = 1.0;
    const double g = 0.5 * (std::sqrt(5.0) - 1.0);
    for (int it = 0; it < 200; ++it) {
      const double a = hi - g * (hi - lo), b = lo + g * (hi - lo);
      if (F(d, A.Sigma, B.Sigma, a) < F(d, A.Sigma, B.Sigma, b))
        lo = a;
      else
        hi = b;
    }
    const double ref = 0.5 * (lo + hi);
    ASSERT_GT(lam, 0.0);
    ASSERT_LT(lam, 1.0);
    EXPECT_NEAR(lam, ref, 1e-6) << "pair " << t;
    const double Fl = F(d, A.Sigma, B.Sigma, lam), Fr = F(d, A.Sigma, B.Sigma, ref);
    EXPECT_GE(Fl, Fr - 1e-13 * std::max(1.0, Fr)) << "pair " << t;
  }
}

TEST(Constraints, PaperManipulabilityDeterminantIsSinSquaredA1) {
  const test::PaperTeam ex = test::paperTeam();
  std::mt19937 rng(42);
  for (const RobotModel& r : ex.team.robots) {
    auto ad = std::make_unique<RobotDataTpl<AD>>(r);
    for (int t = 0; t < 20; ++t) {
      const VecJ<double> q = test::randomConfiguration(r, rng, 3.0, 0.0);
      const ValueGradient vg = manipulabilityDeterminantGradient(r, *ad, q);
      EXPECT_NEAR(vg.value, std::pow(std::sin(q(2)), 2), 1e-12);
      EXPECT_NEAR(vg.gradient(2), 2 * std::sin(q(2)) * std::cos(q(2)), 1e-12);
      EXPECT_NEAR(vg.gradient(3), 0.0, 1e-12);
    }
  }
}

// every constraint function's gradient against central finite differences
TEST(Constraints, GradientsMatchFiniteDifferences) {
  std::vector<CoupledAgentModel> agents = test::paperTeam().agents;
  const test::AerialTeam at = test::makeAerialTeam();
  agents.insert(agents.end(), at.agents.begin(), at.agents.end());
  const Ellipsoid obstacle = test::paperTeam().obstacle;
  std::mt19937 rng(43);
  int checked = 0;
  for (const CoupledAgentModel& a : agents) {
    auto ad = std::make_unique<RobotDataTpl<AD>>(a.robot);
    RobotData d(a.robot);
    int nvol = 0;
    for (const Link& l : a.robot.links) nvol += static_cast<int>(l.volumes.size());
    for (int t = 0; t < 5; ++t) {
      const VecJ<double> q = test::randomConfiguration(a.robot, rng, 2.0, 0.1);
      // an obstacle and another agent's volume near this configuration
      forwardKinematics(a.robot, d, q);
      Ellipsoid obs = obstacle;
      obs.center = d.p_E + Eigen::Vector3d(0.9, -0.4, 0.3);
      const WorldEllipsoid<double> other{d.p_E + Eigen::Vector3d(-0.3, 0.8, -0.2),
                                         Eigen::Vector3d(0.2, 0.3, 0.4).asDiagonal()};
      using F = std::function<double(const VecJ<double>&)>;
      std::vector<std::pair<F, ValueGradient>> cases;
      for (int k = 0; k < nvol; ++k) {
        cases.emplace_back(
            [&, k](const VecJ<double>& y) {
              return agentObstacleSeparation(a.robot, *ad, y, k, obs).value;
            },
            agentObstacleSeparation(a.robot, *ad, q, k, obs));
        cases.emplace_back(
            [&, k](const VecJ<double>& y) {
              return agentAgentSeparation(a.robot, *ad, y, k, other).value;
            },
            agentAgentSeparation(a.robot, *ad, q, k, other));
      }
      cases.emplace_back(
          [&](const VecJ<double>& y) { return objectObstacleSeparation(a, *ad, y, obs).value; },
          objectObstacleSeparation(a, *ad, q, obs));
      cases.emplace_back(
          [&](const VecJ<double>& y) {
            return manipulabilityDeterminantGradient(a.robot, *ad, y).value;
          },
          manipulabilityDeterminantGradient(a.robot, *ad, q));
      cases.emplace_back([&](const VecJ<double>& y) { return objectPitch(a, *ad, y).value; },
                         objectPitch(a, *ad, q));
      for (const auto& c : cases) {
        // (named, not a structured binding: clang 14, the sanitizer trees' compiler, cannot
        // capture one in a lambda)
        const auto& f = c.first;
        const auto& vg = c.second;
        EXPECT_NEAR(f(q), vg.value, 1e-14);
        const Eigen::MatrixXd fd = test::finiteDifference<VecJ<double>>(
            [&](const VecJ<double>& y) { return Eigen::VectorXd::Constant(1, f(y)); }, q);
        EXPECT_TRUE(test::nearRelative(Eigen::MatrixXd(vg.gradient.transpose()), fd, 1e-6))
            << a.robot.name;
        ++checked;
      }
    }
  }
  EXPECT_GT(checked, 100);
}

TEST(Constraints, PaperStartIsClearOfTheObstacleButTheStraightPathIsNot) {
  const test::PaperTeam ex = test::paperTeam();
  auto ad = std::make_unique<RobotDataTpl<AD>>(ex.agents[0].robot);
  EXPECT_GT(objectObstacleSeparation(ex.agents[0], *ad, ex.q_start[0], ex.obstacle).value, 0.0);
  VecJ<double> mid = ex.q_start[0];
  mid(0) += 2.5;  // half way along the straight line: the plate is in the sphere
  EXPECT_LT(objectObstacleSeparation(ex.agents[0], *ad, mid, ex.obstacle).value, 0.0);
}

}  // namespace
}  // namespace cotrans
