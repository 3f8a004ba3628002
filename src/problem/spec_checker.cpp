#include "cotrans/problem/spec_checker.hpp"

#include <cmath>
#include <sstream>

#include <Eigen/Eigenvalues>

#include "cotrans/problem/limits.hpp"

namespace cotrans {

void SpecChecker::fail(const std::string& path, const std::string& what) const {
  throw ScenarioError(source_ + ": " + path + ": " + what);
}

void SpecChecker::positive(const std::string& path, double v) const {
  if (!(std::isfinite(v) && v > 0.0)) fail(path, "finite positive value expected, got " + str(v));
}

void SpecChecker::positiveOrInf(const std::string& path, double v) const {
  if (!(v > 0.0)) fail(path, "positive value (or .inf) expected, got " + str(v));
}

void SpecChecker::positiveDiagonal(const std::string& path, const Eigen::VectorXd& v,
                                   Eigen::Index n, const std::string& what) const {
  if (v.size() != n)
    fail(path, std::to_string(n) + " diagonal entries expected (or one scalar), got " +
                   std::to_string(v.size()));
  for (Eigen::Index k = 0; k < v.size(); ++k)
    if (!(std::isfinite(v(k)) && v(k) > 0.0))
      fail(path + "[" + std::to_string(k) + "]", "finite positive value expected (" + what +
                                                     " must be positive definite), got " +
                                                     str(v(k)));
}

void SpecChecker::range(const std::string& path, double v, double lo, double hi,
                        const std::string& unit) const {
  if (!(std::isfinite(v) && v >= lo && v <= hi))
    fail(path, "value in [" + str(lo) + ", " + str(hi) + "]" + (unit.empty() ? "" : " " + unit) +
                   " expected, got " + str(v));
}

void SpecChecker::rangeOrInf(const std::string& path, double v, double lo, double hi,
                             const std::string& unit) const {
  if (std::isinf(v) && v > 0) return;
  if (!(v >= lo && v <= hi))
    fail(path, "value in [" + str(lo) + ", " + str(hi) + "]" + (unit.empty() ? "" : " " + unit) +
                   " or .inf expected, got " + str(v));
}

void SpecChecker::range(const std::string& path, const Eigen::VectorXd& v, double lo, double hi,
                        const std::string& unit) const {
  for (Eigen::Index k = 0; k < v.size(); ++k)
    range(path + "[" + std::to_string(k) + "]", v(k), lo, hi, unit);
}

void SpecChecker::inertia(const std::string& path, const Eigen::Matrix3d& I) const {
  if (!I.allFinite() || (I - I.transpose()).norm() > 1e-9 * (1.0 + I.norm()))
    fail(path, "finite symmetric 3 x 3 matrix expected");
  const Eigen::Vector3d ev = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(I).eigenvalues();
  if (!(ev(0) >= kMinInertia && ev(2) <= kMaxInertia))
    fail(path, "positive definite inertia with principal moments in [" + str(kMinInertia) + ", " +
                   str(kMaxInertia) + "] kg m^2 expected, got " + str(Eigen::VectorXd(ev)));
  if (ev(0) + ev(1) < ev(2) * (1.0 - 1e-9))
    fail(path, "principal moments " + str(Eigen::VectorXd(ev)) +
                   " violate the triangle inequality I1 + I2 >= I3 (no rigid body has them)");
}

void SpecChecker::jointLimits(const std::string& path, double lo, double hi) const {
  auto ok = [](double v) { return std::isinf(v) || std::abs(v) <= kMaxJointLimit; };
  if (!(ok(lo) && ok(hi) && lo < hi))
    fail(path, "[lower, upper] with lower < upper, each within +-" + str(kMaxJointLimit) +
                   " or infinite, expected, got [" + str(lo) + ", " + str(hi) + "]");
}

std::string SpecChecker::str(double v) {
  std::ostringstream os;
  os.precision(6);
  os << v;
  return os.str();
}

std::string SpecChecker::str(const Eigen::VectorXd& v) {
  std::ostringstream os;
  os.precision(6);
  os << "[";
  for (Eigen::Index k = 0; k < v.size(); ++k) os << (k ? ", " : "") << v(k);
  os << "]";
  return os.str();
}

}  // namespace cotrans
