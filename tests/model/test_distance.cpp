#include "cotrans/model/distance.hpp"

#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include <Eigen/Geometry>

namespace cotrans {
namespace {

using Eigen::Matrix3d;
using Eigen::Vector3d;

WorldEllipsoid<double> ellipsoid(const Vector3d& c, const Vector3d& semi,
                                 const Matrix3d& R = Matrix3d::Identity()) {
  WorldEllipsoid<double> e;
  e.c = c;
  e.Sigma = R * semi.cwiseProduct(semi).asDiagonal() * R.transpose();
  return e;
}

Matrix3d randomRotation(std::mt19937& rng) {
  std::normal_distribution<double> nd;
  Eigen::Quaterniond q(nd(rng), nd(rng), nd(rng), nd(rng));
  return q.normalized().toRotationMatrix();
}

WorldEllipsoid<double> randomEllipsoid(std::mt19937& rng, double box, double amin = 0.05,
                                       double amax = 1.5) {
  std::uniform_real_distribution<double> pos(-box, box), ax(amin, amax);
  return ellipsoid(Vector3d(pos(rng), pos(rng), pos(rng)), Vector3d(ax(rng), ax(rng), ax(rng)),
                   randomRotation(rng));
}

// inside-ness (x - c)^T Sigma^-1 (x - c)
double level(const WorldEllipsoid<double>& e, const Vector3d& x) {
  return (x - e.c).dot(e.Sigma.llt().solve(x - e.c));
}

// Euclidean projection of p onto the solid ellipsoid: x = c + Q diag(s / (s + mu)) Q^T (p - c)
// with mu >= 0 found by bisection on the (monotone) boundary condition
Vector3d project(const WorldEllipsoid<double>& e, const Vector3d& p) {
  if (level(e, p) <= 1.0) return p;
  Eigen::SelfAdjointEigenSolver<Matrix3d> es(e.Sigma);
  const Vector3d s = es.eigenvalues();
  const Vector3d y = es.eigenvectors().transpose() * (p - e.c);
  auto h = [&](double mu) {
    double v = 0.0;
    for (int k = 0; k < 3; ++k) v += y(k) * y(k) * s(k) / ((s(k) + mu) * (s(k) + mu));
    return v - 1.0;
  };
  double lo = 0.0, hi = 1.0;
  while (h(hi) > 0.0) hi *= 2.0;
  for (int it = 0; it < 200 && hi - lo > 1e-16 * hi; ++it) {
    const double mid = 0.5 * (lo + hi);
    (h(mid) > 0.0 ? lo : hi) = mid;
  }
  const double mu = hi;
  Vector3d x;
  for (int k = 0; k < 3; ++k) x(k) = y(k) * s(k) / (s(k) + mu);
  return e.c + es.eigenvectors() * x;
}

// independent reference for disjoint sets: alternating projections; the distance of the pair of
// feasible points is an upper bound that decreases to the distance
double alternatingProjections(const WorldEllipsoid<double>& A, const WorldEllipsoid<double>& B) {
  Vector3d y = B.c, x = project(A, y);
  double dist = (x - y).norm();
  for (int it = 0; it < 200000; ++it) {
    y = project(B, x);
    x = project(A, y);
    const double dn = (x - y).norm();
    if (dist - dn < 1e-15) {
      dist = std::min(dist, dn);
      break;
    }
    dist = dn;
  }
  return dist;
}

WorldEllipsoid<double> translated(WorldEllipsoid<double> e, const Vector3d& t) {
  e.c += t;
  return e;
}

// independent reference for overlapping sets: the shortest translation of B that separates the
// sets (sign of ellipsoidSeparation), by bisection along each of many directions
double penetrationDepthBySearch(const WorldEllipsoid<double>& A, const WorldEllipsoid<double>& B,
                                int directions) {
  const double big =
      2.0 * ((B.c - A.c).norm() + std::sqrt(A.Sigma.trace()) + std::sqrt(B.Sigma.trace()));
  double best = 1e300;
  const double golden = M_PI * (3.0 - std::sqrt(5.0));
  for (int k = 0; k < directions; ++k) {
    // Fibonacci sphere
    const double z = 1.0 - 2.0 * (k + 0.5) / directions;
    const double r = std::sqrt(1.0 - z * z);
    const Vector3d m(r * std::cos(golden * k), r * std::sin(golden * k), z);
    double lo = 0.0, hi = std::min(big, best);
    if (ellipsoidSeparation<double>(A, translated(B, hi * m)) <= 0.0) continue;
    for (int it = 0; it < 40; ++it) {
      const double mid = 0.5 * (lo + hi);
      (ellipsoidSeparation<double>(A, translated(B, mid * m)) > 0.0 ? hi : lo) = mid;
    }
    best = std::min(best, hi);
  }
  return best;
}

void expectWitnessesConsistent(const WorldEllipsoid<double>& A, const WorldEllipsoid<double>& B,
                               const EllipsoidDistance& r) {
  EXPECT_NEAR(level(A, r.point_a), 1.0, 1e-9);
  EXPECT_NEAR(level(B, r.point_b), 1.0, 1e-9);
  EXPECT_NEAR(r.normal.norm(), 1.0, 1e-12);
  EXPECT_LT((r.point_b - r.point_a - r.distance * r.normal).norm(), 1e-9);
}

TEST(Distance, SpheresMatchClosedFormOnBothSidesOfContact) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> pos(-2.0, 2.0), rad(0.05, 1.0);
  int separated = 0, overlapping = 0;
  for (int k = 0; k < 300; ++k) {
    const double ra = rad(rng), rb = rad(rng);
    const Vector3d ca(pos(rng), pos(rng), pos(rng)), cb(pos(rng), pos(rng), pos(rng));
    const auto A = ellipsoid(ca, Vector3d::Constant(ra)), B = ellipsoid(cb, Vector3d::Constant(rb));
    const EllipsoidDistance r = ellipsoidDistance(A, B);
    const double expected = (cb - ca).norm() - ra - rb;
    EXPECT_NEAR(r.distance, expected, 1e-10);
    EXPECT_TRUE(r.converged);
    expectWitnessesConsistent(A, B, r);
    (expected > 0 ? separated : overlapping)++;
  }
  EXPECT_GT(separated, 50);
  EXPECT_GT(overlapping, 10);
  // concentric: the shortest separating translation is ra + rb in any direction
  EXPECT_NEAR(ellipsoidSignedDistance(ellipsoid(Vector3d::Zero(), Vector3d::Constant(0.3)),
                                      ellipsoid(Vector3d::Zero(), Vector3d::Constant(0.5))),
              -0.8, 1e-10);
}

// ellipsoids on the x axis, x the smallest semi-axis of both: the tips are the closest pair
// (a KKT pair of a convex problem), and when overlapping the shortest separating translation is
// along x (h_{A-B}(n) >= (a1 + b1) - t n_x for a1, b1 the smallest semi-axes)
TEST(Distance, AxisAlignedEllipsoidsMatchClosedForm) {
  const Matrix3d I = Matrix3d::Identity();
  for (const double t : {3.0, 1.5, 0.31, 0.3 + 1e-6, 0.3 + 1e-9, 0.3, 0.3 - 1e-9, 0.25, 0.1}) {
    const auto A = ellipsoid(Vector3d::Zero(), Vector3d(0.1, 1.0, 0.7), I);
    const auto B = ellipsoid(Vector3d(t, 0, 0), Vector3d(0.2, 0.5, 1.2), I);
    const EllipsoidDistance r = ellipsoidDistance(A, B);
    EXPECT_NEAR(r.distance, t - 0.3, 1e-11) << "t = " << t;
    expectWitnessesConsistent(A, B, r);
  }
  // the long axes along x (not the smallest): separated case still at the tips
  for (const double t : {5.0, 3.01, 3.0 + 1e-9}) {
    const auto A = ellipsoid(Vector3d::Zero(), Vector3d(2.0, 0.3, 0.4), I);
    const auto B = ellipsoid(Vector3d(t, 0, 0), Vector3d(1.0, 0.2, 0.6), I);
    EXPECT_NEAR(ellipsoidSignedDistance(A, B), t - 3.0, 1e-11) << "t = " << t;
  }
}

// very flat plates 1 x 0.05 x 1 (the paper's plate is 0.75 x 0.1 x 0.75), stacked and tilted
TEST(Distance, FlatPlatesAreExactIncludingNearlyTouching) {
  std::mt19937 rng(5);
  const Vector3d plate(1.0, 0.05, 1.0);
  for (const double gap : {1.0, 1e-3, 1e-6, 1e-9, 0.0, -1e-9, -1e-4, -0.02}) {
    const Matrix3d R = randomRotation(rng);
    const Vector3d p = Vector3d(0.3, -1.0, 2.0);
    const auto A = ellipsoid(p, plate, R);
    const auto B = ellipsoid(p + R * Vector3d(0, 0.1 + gap, 0), plate, R);
    const EllipsoidDistance r = ellipsoidDistance(A, B);
    EXPECT_NEAR(r.distance, gap, 1e-11) << "gap " << gap;
    EXPECT_NEAR(std::abs(r.normal.dot(R.col(1))), 1.0, 1e-6) << "gap " << gap;
  }
}

// moving B towards A along the optimal normal keeps the witness pair a KKT pair, so the distance
// becomes any chosen gap exactly: generic shapes at 1e-3 .. 1e-10 m
TEST(Distance, NearlyTouchingGenericPairsAreExact) {
  std::mt19937 rng(17);
  int tested = 0;
  while (tested < 50) {
    const auto A = randomEllipsoid(rng, 2.0), B0 = randomEllipsoid(rng, 2.0);
    const EllipsoidDistance r0 = ellipsoidDistance(A, B0);
    if (r0.distance <= 0.05) continue;
    ++tested;
    for (const double gap : {1e-3, 1e-6, 1e-8, 1e-10, 0.0}) {
      const auto B = translated(B0, -(r0.distance - gap) * r0.normal);
      const EllipsoidDistance r = ellipsoidDistance(A, B);
      EXPECT_NEAR(r.distance, gap, 1e-11) << "gap " << gap;
      EXPECT_LT((r.point_a - r0.point_a).norm(), 1e-4) << "gap " << gap;
    }
  }
}

TEST(Distance, RandomDisjointPairsMatchAlternatingProjections) {
  std::mt19937 rng(23);
  int tested = 0;
  double worst = 0.0;
  while (tested < 200) {
    const auto A = randomEllipsoid(rng, 2.5), B = randomEllipsoid(rng, 2.5);
    if (ellipsoidSeparation<double>(A, B) <= 0.02) continue;
    ++tested;
    const EllipsoidDistance r = ellipsoidDistance(A, B);
    const double ref = alternatingProjections(A, B);
    EXPECT_TRUE(r.converged);
    // r.distance is a lower bound (dual), ref an upper bound (a feasible pair)
    EXPECT_LE(r.distance, ref + 1e-12);
    EXPECT_NEAR(r.distance, ref, 1e-9);
    EXPECT_NEAR((r.point_b - r.point_a).norm(), r.distance, 1e-9);
    expectWitnessesConsistent(A, B, r);
    worst = std::max(worst, std::abs(r.distance - ref));
  }
  RecordProperty("worst_abs_error_m", std::to_string(worst));
}

TEST(Distance, RandomOverlappingPairsMatchSearchOverTranslations) {
  std::mt19937 rng(29);
  int tested = 0;
  while (tested < 12) {
    const auto A = randomEllipsoid(rng, 0.6, 0.05, 1.0), B = randomEllipsoid(rng, 0.6, 0.05, 1.0);
    if (ellipsoidSeparation<double>(A, B) >= -0.05) continue;
    ++tested;
    const EllipsoidDistance r = ellipsoidDistance(A, B);
    ASSERT_LT(r.distance, 0.0);
    const double depth = -r.distance;
    // translating B by the depth along the normal makes the sets just touch
    EXPECT_GT(ellipsoidSeparation<double>(A, translated(B, depth * (1 + 1e-6) * r.normal)), 0.0);
    EXPECT_LT(ellipsoidSeparation<double>(A, translated(B, depth * (1 - 1e-6) * r.normal)), 0.0);
    // and no direction needs a shorter translation (the global optimum was found)
    const double ref = penetrationDepthBySearch(A, B, 1500);
    EXPECT_LE(depth, ref + 1e-9);
    EXPECT_GT(depth, ref - 0.02 * ref - 1e-3);
    expectWitnessesConsistent(A, B, r);
  }
}

TEST(Distance, SignAgreesWithEllipsoidSeparation) {
  std::mt19937 rng(31);
  int pos = 0, neg = 0;
  for (int k = 0; k < 3000; ++k) {
    const auto A = randomEllipsoid(rng, 1.5), B = randomEllipsoid(rng, 1.5);
    const double sigma = ellipsoidSeparation<double>(A, B);
    if (std::abs(sigma) < 1e-6) continue;
    const double dist = ellipsoidSignedDistance(A, B);
    EXPECT_EQ(sigma > 0.0, dist > 0.0) << "sigma " << sigma << " distance " << dist;
    (sigma > 0 ? pos : neg)++;
  }
  EXPECT_GT(pos, 300);
  EXPECT_GT(neg, 300);
}

TEST(Distance, IsSymmetricAndInvariantUnderRigidMotion) {
  std::mt19937 rng(37);
  std::uniform_real_distribution<double> pos(-3.0, 3.0);
  for (int k = 0; k < 500; ++k) {
    const auto A = randomEllipsoid(rng, 1.5), B = randomEllipsoid(rng, 1.5);
    const EllipsoidDistance ab = ellipsoidDistance(A, B), ba = ellipsoidDistance(B, A);
    EXPECT_NEAR(ab.distance, ba.distance, 1e-10);
    const Matrix3d R = randomRotation(rng);
    const Vector3d t(pos(rng), pos(rng), pos(rng));
    auto move = [&](WorldEllipsoid<double> e) {
      e.c = R * e.c + t;
      e.Sigma = R * e.Sigma * R.transpose();
      return e;
    };
    const EllipsoidDistance m = ellipsoidDistance(move(A), move(B));
    EXPECT_NEAR(m.distance, ab.distance, 1e-10);
    if (ab.distance > 1e-3) {
      EXPECT_LT((ba.normal + ab.normal).norm(), 1e-6);
      EXPECT_LT((m.point_a - (R * ab.point_a + t)).norm(), 1e-6);
    }
  }
}

}  // namespace
}  // namespace cotrans
