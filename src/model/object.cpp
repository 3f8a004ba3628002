#include "cotrans/model/object.hpp"

#include <stdexcept>

#include <Eigen/Eigenvalues>

namespace cotrans {

void ObjectModel::validate() const {
  auto fail = [this](const std::string& field, const std::string& why) {
    throw std::invalid_argument("object '" + name + "': " + field + ": " + why);
  };
  if (!(mass > 0.0) || !std::isfinite(mass)) fail("mass", "finite positive value expected");
  if (!inertia.allFinite() || (inertia - inertia.transpose()).norm() > 1e-12)
    fail("inertia", "finite symmetric matrix expected");
  const Eigen::Vector3d ev = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(inertia).eigenvalues();
  if (!(ev.minCoeff() > 0.0)) fail("inertia", "positive definite expected");
  if (ev(0) + ev(1) < ev(2) - 1e-9) fail("inertia", "triangle inequality violated");
  if (!(volume.semi_axes.minCoeff() > 0.0) || !volume.semi_axes.allFinite())
    fail("volume.semi_axes", "finite positive values expected");
  if (!volume.center.allFinite()) fail("volume.center", "finite vector expected");
  if ((volume.R.transpose() * volume.R - Eigen::Matrix3d::Identity()).norm() > 1e-9 ||
      std::abs(volume.R.determinant() - 1.0) > 1e-9)
    fail("volume.R", "rotation matrix expected");
  if (task.empty() || task.size() > 6) fail("task", "1 to 6 components expected");
  if (!gravity.allFinite()) fail("gravity", "finite vector expected");
}

}  // namespace cotrans
