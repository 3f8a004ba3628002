#include "cotrans/model/mismatch.hpp"

#include <cmath>
#include <random>
#include <stdexcept>
#include <string>

namespace cotrans {

namespace {

// uniform on [-range, range] from one 32-bit draw (the same on every standard library)
double draw(std::mt19937& rng, double range) {
  const double u = static_cast<double>(rng()) / 4294967295.0;  // [0, 1]
  return range * (2.0 * u - 1.0);
}

}  // namespace

TeamModel mismatchedTeam(const TeamModel& team, const ModelMismatch& mm) {
  if (!(mm.mass_scale > 0.0) || !std::isfinite(mm.mass_scale))
    throw std::invalid_argument("mismatch: mass_scale: finite positive value expected");
  if (!(mm.inertia_scale > 0.0) || !std::isfinite(mm.inertia_scale))
    throw std::invalid_argument("mismatch: inertia_scale: finite positive value expected");
  if (!(mm.range >= 0.0 && mm.range < 1.0))
    throw std::invalid_argument("mismatch: range: value in [0, 1) expected");
  TeamModel t = team;
  std::mt19937 rng(mm.seed);
  auto scale = [&](double& mass, Eigen::Matrix3d& inertia) {
    const double fm = mm.mass_scale * (1.0 + draw(rng, mm.range));
    const double fi = mm.inertia_scale * (1.0 + draw(rng, mm.range));
    mass *= fm;
    inertia *= fi;
  };
  for (RobotModel& r : t.robots)
    for (Link& l : r.links)
      if (l.mass > 0.0) scale(l.mass, l.inertia);
  scale(t.object.mass, t.object.inertia);
  return t;
}

}  // namespace cotrans
