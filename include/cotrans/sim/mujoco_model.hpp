// A MuJoCo model built from MJCF text (RAII owner of mjModel and mjData), with the joint-space
// quantities the cross-checks compare against: mj_fullM and qfrc_bias.
#pragma once

#include <memory>
#include <string>

#include <Eigen/Core>

struct mjModel_;
struct mjData_;

namespace cotrans {

/// MuJoCo's version as "major.minor.patch" (from mj_version()).
std::string mujocoVersion();

class MujocoModel {
 public:
  /// Compiles `xml`; throws std::runtime_error with MuJoCo's message when it fails.
  explicit MujocoModel(const std::string& xml);
  ~MujocoModel();
  MujocoModel(const MujocoModel&) = delete;
  MujocoModel& operator=(const MujocoModel&) = delete;
  MujocoModel(MujocoModel&&) noexcept;
  MujocoModel& operator=(MujocoModel&&) noexcept;

  int nq() const;
  int nv() const;
  /// Dense joint-space inertia (mj_fullM) and bias forces qfrc_bias = C(q, qd) qd + g(q).
  void jointSpaceTerms(const Eigen::VectorXd& q, const Eigen::VectorXd& qd, Eigen::MatrixXd& M,
                       Eigen::VectorXd& bias);

  mjModel_* model() { return m_; }
  mjData_* data() { return d_; }
  const mjModel_* model() const { return m_; }
  const mjData_* data() const { return d_; }

 private:
  mjModel_* m_ = nullptr;
  mjData_* d_ = nullptr;
};

}  // namespace cotrans
