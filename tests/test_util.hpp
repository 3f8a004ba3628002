// Shared helpers of the test suite: seeded random states, central finite differences.
#pragma once

#include <cmath>
#include <functional>
#include <random>
#include <stdexcept>
#include <string>

#include <gtest/gtest.h>

#include "cotrans/common/types.hpp"
#include "cotrans/model/robot.hpp"

namespace cotrans::test {

/// Random joint positions inside the finite limits (margin keeps clear of them), in
/// [-range, range] for unbounded joints.
inline VecJ<double> randomConfiguration(const RobotModel& r, std::mt19937& rng, double range = 2.0,
                                        double margin = 0.05) {
  std::uniform_real_distribution<double> uni(0.0, 1.0);
  VecJ<double> q(r.nq());
  for (int k = 0; k < r.nq(); ++k) {
    const Joint& j = r.joints[static_cast<std::size_t>(k)];
    const double lo = std::isfinite(j.lower) ? j.lower + margin : -range;
    const double hi = std::isfinite(j.upper) ? j.upper - margin : range;
    q(k) = lo + (hi - lo) * uni(rng);
  }
  return q;
}

/// n uniform draws in [-scale, scale], as any vector type V (VecJ by default: at most
/// kMaxJoints entries, so a longer one, a team's, is an error rather than a write past its
/// buffer; ASan found one).
template <class V = VecJ<double>>
V randomVector(int n, std::mt19937& rng, double scale = 1.0) {
  if (V::MaxRowsAtCompileTime != Eigen::Dynamic && n > V::MaxRowsAtCompileTime)
    throw std::invalid_argument("randomVector: " + std::to_string(n) + " entries, at most " +
                                std::to_string(V::MaxRowsAtCompileTime));
  std::uniform_real_distribution<double> uni(-scale, scale);
  V v(n);
  for (int k = 0; k < n; ++k) v(k) = uni(rng);
  return v;
}

/// Central finite-difference Jacobian of f: R^n -> R^m.
template <class VecIn>
Eigen::MatrixXd finiteDifference(const std::function<Eigen::VectorXd(const VecIn&)>& f,
                                 const VecIn& x, double h = 1e-6) {
  const Eigen::VectorXd f0 = f(x);
  Eigen::MatrixXd J(f0.size(), x.size());
  for (int k = 0; k < x.size(); ++k) {
    VecIn xp = x, xm = x;
    xp(k) += h;
    xm(k) -= h;
    J.col(k) = (f(xp) - f(xm)) / (2.0 * h);
  }
  return J;
}

/// Elementwise |a - b| <= rel * (1 + |b|): relative agreement with an absolute floor.
inline ::testing::AssertionResult nearRelative(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b,
                                               double rel) {
  if (a.rows() != b.rows() || a.cols() != b.cols())
    return ::testing::AssertionFailure() << "size mismatch";
  for (Eigen::Index r = 0; r < a.rows(); ++r)
    for (Eigen::Index c = 0; c < a.cols(); ++c)
      if (!(std::abs(a(r, c) - b(r, c)) <= rel * (1.0 + std::abs(b(r, c)))))
        return ::testing::AssertionFailure()
               << "entry (" << r << "," << c << "): " << a(r, c) << " vs " << b(r, c);
  return ::testing::AssertionSuccess();
}

}  // namespace cotrans::test
