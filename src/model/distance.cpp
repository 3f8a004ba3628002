#include "cotrans/model/distance.hpp"

#include <algorithm>
#include <cmath>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>

namespace cotrans {

namespace {

using Eigen::Matrix3d;
using Eigen::Vector3d;

struct Problem {
  Vector3d d;
  Matrix3d Sa, Sb;
  double scale;  // a length of the problem: |d| + sqrt(tr Sa) + sqrt(tr Sb)
};

double gValue(const Problem& p, const Vector3d& n) {
  return n.dot(p.d) - std::sqrt(n.dot(p.Sa * n)) - std::sqrt(n.dot(p.Sb * n));
}

struct Climb {
  double g = -1e300;
  Vector3d n = Vector3d::UnitX();
  int iterations = 0;
  bool converged = false;
};

// safeguarded Riemannian Newton ascent of g on the unit sphere from n0 (|n0| > 0)
Climb climb(const Problem& p, const Vector3d& n0) {
  constexpr int kMaxIterations = 60;
  constexpr double kMaxStep = 0.5;  // rad
  const double tol = 1e-12 * p.scale;
  Climb c;
  Vector3d n = n0.normalized();
  double g = gValue(p, n);
  for (int it = 0; it < kMaxIterations; ++it) {
    const Vector3d ua = p.Sa * n, ub = p.Sb * n;
    const double sa = std::sqrt(n.dot(ua)), sb = std::sqrt(n.dot(ub));
    const Vector3d G = p.d - ua / sa - ub / sb;
    const Matrix3d H = -(p.Sa / sa - ua * ua.transpose() / (sa * sa * sa)) -
                       (p.Sb / sb - ub * ub.transpose() / (sb * sb * sb));
    // orthonormal tangent basis t1, t2 at n
    int k = 0;
    n.cwiseAbs().minCoeff(&k);
    const Vector3d t1 = n.cross(Vector3d::Unit(k)).normalized();
    const Vector3d t2 = n.cross(t1);
    const Eigen::Vector2d rg(t1.dot(G), t2.dot(G));
    if (rg.norm() <= tol) {
      c.converged = true;
      break;
    }
    c.iterations = it + 1;
    // M = -(Riemannian Hessian) = -T^T H T + (n^T G) I, and n^T G = g (g is 1-homogeneous)
    Eigen::Matrix2d M;
    M(0, 0) = -t1.dot(H * t1) + g;
    M(1, 1) = -t2.dot(H * t2) + g;
    M(0, 1) = M(1, 0) = -t1.dot(H * t2);
    const double half_tr = 0.5 * (M(0, 0) + M(1, 1));
    const double rad = std::hypot(0.5 * (M(0, 0) - M(1, 1)), M(0, 1));
    const double min_eig = half_tr - rad;
    const double floor = 1e-6 * p.scale;
    if (min_eig < floor) M.diagonal().array() += 0.1 * p.scale - min_eig;  // not concave here
    Eigen::Vector2d xi = M.inverse() * rg;
    if (xi.norm() > kMaxStep) xi *= kMaxStep / xi.norm();
    const double slope = rg.dot(xi);
    double alpha = 1.0;
    bool accepted = false;
    for (int ls = 0; ls < 40; ++ls, alpha *= 0.5) {
      const Vector3d nn = (n + alpha * (xi(0) * t1 + xi(1) * t2)).normalized();
      const double gn = gValue(p, nn);
      // Armijo, with a rounding allowance so the quadratic phase is not rejected
      if (gn >= g + 1e-4 * alpha * slope - 4e-16 * p.scale) {
        n = nn;
        g = gn;
        accepted = true;
        break;
      }
    }
    if (!accepted) break;
  }
  c.g = g;
  c.n = n;
  return c;
}

}  // namespace

EllipsoidDistance ellipsoidDistance(const WorldEllipsoid<double>& A,
                                    const WorldEllipsoid<double>& B) {
  Problem p;
  p.d = B.c - A.c;
  p.Sa = A.Sigma;
  p.Sb = B.Sigma;
  const double dn = p.d.norm();
  p.scale = dn + std::sqrt(p.Sa.trace()) + std::sqrt(p.Sb.trace());

  Climb best;
  int iterations = 0;
  auto consider = [&](const Climb& c) {
    iterations += c.iterations;
    if (c.g > best.g) best = c;
  };
  bool done = false;
  Vector3d n_sep = Vector3d::UnitX();
  if (dn > 1e-12 * p.scale) {
    // disjoint: any start with g > 0 climbs to the unique maximum
    const Vector3d n1 = p.d / dn;
    const Vector3d n2 = (p.Sa + p.Sb).llt().solve(p.d).normalized();
    const double g1 = gValue(p, n1), g2 = gValue(p, n2);
    if (std::max(g1, g2) > 0.0) {
      consider(climb(p, g1 >= g2 ? n1 : n2));
      done = true;
    } else {
      // the normal of the plane separating the sigma-scaled ellipsoids (constraints.hpp)
      const double lam = ellipsoidSeparationLambda(p.d, p.Sa, p.Sb);
      n_sep = (lam * p.Sa + (1.0 - lam) * p.Sb).llt().solve(p.d).normalized();
      if (gValue(p, n_sep) > 0.0) {
        consider(climb(p, n_sep));
        done = true;
      }
    }
  }
  if (!done) {
    // overlapping (or touching): several local maxima are possible; climb from many starts
    Vector3d starts[10];
    int ns = 0;
    if (dn > 1e-12 * p.scale) {
      starts[ns++] = p.d / dn;
      starts[ns++] = n_sep;
    }
    Eigen::SelfAdjointEigenSolver<Matrix3d> es;
    for (const Matrix3d* S : {&p.Sa, &p.Sb}) {
      es.computeDirect(*S);
      for (int k = 0; k < 3; ++k) starts[ns++] = es.eigenvectors().col(k);
    }
    const Matrix3d Ssum = p.Sa + p.Sb;
    es.computeDirect(Ssum);
    for (int k = 0; k < 2; ++k) starts[ns++] = es.eigenvectors().col(k);
    for (int s = 0; s < ns; ++s) {
      if (!starts[s].allFinite() || starts[s].norm() < 0.5) continue;
      consider(climb(p, starts[s]));
      consider(climb(p, -starts[s]));
    }
  }

  EllipsoidDistance r;
  const Vector3d& n = best.n;
  r.distance = best.g;
  r.normal = n;
  r.point_a = A.c + p.Sa * n / std::sqrt(n.dot(p.Sa * n));
  r.point_b = B.c - p.Sb * n / std::sqrt(n.dot(p.Sb * n));
  r.iterations = iterations;
  r.converged = best.converged;
  return r;
}

}  // namespace cotrans
