// A MuJoCo model built from MJCF text (RAII owner of mjModel and mjData), with the joint-space
// quantities the cross-checks compare against: mj_fullM and qfrc_bias.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "cotrans/model/robot.hpp"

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

/// The buoyancy of one robot's links in a MuJoCo model generated from it (model/mjcf.hpp), which
/// MuJoCo 2.2.2 cannot express itself: the force -rho V_l gravity at each centre of buoyancy
/// site (docs/model.md, "Buoyancy"), mapped to generalized forces through the site's body.
/// Built once; addTo does not allocate on the heap.
class MujocoBuoyancy {
 public:
  /// The sites of `robot`'s buoyant links, named with `prefix` (teamAgentPrefix(i) in a team,
  /// empty for robotToMjcf); the forces rho V_l gravity with the robot's fluid_density and
  /// gravity. Throws std::runtime_error when a site is missing.
  MujocoBuoyancy(const mjModel_* m, const RobotModel& robot, const std::string& prefix);
  /// Adds the generalized forces of every buoyancy force to qfrc (dim nv), at the kinematics in
  /// d (after mj_kinematics and mj_comPos: mj_step1 or mj_forward).
  void addTo(const mjModel_* m, mjData_* d, double* qfrc) const;
  bool empty() const { return site_.empty(); }

 private:
  std::vector<int> site_, body_;
  std::vector<Eigen::Vector3d> force_;
};

}  // namespace cotrans
