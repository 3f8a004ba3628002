// Validation of a description's fields: every failure is a ScenarioError naming the source (the
// file), the field path (e.g. `agents[2].load_share`) and what was expected. Used by each layer
// that validates its part of a scenario (problem/, agent/, sim/).
#pragma once

#include <stdexcept>
#include <string>

#include <Eigen/Core>

namespace cotrans {

/// Invalid scenario description. The message names the source (file), the field path (e.g.
/// `agents[2].load_share`) and what was expected.
class ScenarioError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Checks of field values against their ranges; each failure throws ScenarioError
/// "<source>: <path>: <what>".
class SpecChecker {
 public:
  explicit SpecChecker(std::string source) : source_(std::move(source)) {}
  const std::string& source() const { return source_; }

  [[noreturn]] void fail(const std::string& path, const std::string& what) const;
  /// finite and > 0
  void positive(const std::string& path, double v) const;
  /// > 0 or +infinity
  void positiveOrInf(const std::string& path, double v) const;
  /// n finite positive entries (a positive definite diagonal named `what`)
  void positiveDiagonal(const std::string& path, const Eigen::VectorXd& v, Eigen::Index n,
                        const std::string& what) const;
  /// v in [lo, hi] (finite)
  void range(const std::string& path, double v, double lo, double hi,
             const std::string& unit = "") const;
  /// v in [lo, hi], or +infinity
  void rangeOrInf(const std::string& path, double v, double lo, double hi,
                  const std::string& unit = "") const;
  /// every entry in [lo, hi] (finite)
  void range(const std::string& path, const Eigen::VectorXd& v, double lo, double hi,
             const std::string& unit = "") const;
  /// a rigid body's rotational inertia: symmetric, positive definite, principal moments within
  /// [kMinInertia, kMaxInertia] and obeying the triangle inequality (a physical body)
  void inertia(const std::string& path, const Eigen::Matrix3d& I) const;
  /// joint limits: lower < upper, each finite within +-kMaxJointLimit or infinite
  void jointLimits(const std::string& path, double lo, double hi) const;

  /// 6 significant digits
  static std::string str(double v);
  static std::string str(const Eigen::VectorXd& v);

 private:
  std::string source_;
};

}  // namespace cotrans
