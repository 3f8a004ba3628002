// Parameter mismatch between the plant and the controllers' model: the plant's masses and
// inertias scaled from the scenario's (style: the plant is not the controller's model). The
// controllers keep the scenario's values; only the plant (sim/plant.hpp, sim/mujoco_plant.hpp)
// is built from the scaled team. Kinematics, grasps and volumes are unchanged.
#pragma once

#include <cstdint>

#include "cotrans/model/team_model.hpp"

namespace cotrans {

/// How the plant's bodies differ from the model. Every body with mass (each link with mass > 0
/// and the object) gets its own factors
///   mass factor    = mass_scale    * (1 + r_m),
///   inertia factor = inertia_scale * (1 + r_I),
/// r_m, r_I drawn uniformly from [-range, range] by a generator seeded with `seed`, in the order
/// robots (team order), their links (chain order), then the object, mass before inertia. The
/// inertia factor multiplies the inertia about the COM; the COM stays where it is.
struct ModelMismatch {
  double mass_scale = 1.0;
  double inertia_scale = 1.0;
  double range = 0.0;  ///< in [0, 1)
  std::uint32_t seed = 1;
  bool active() const { return mass_scale != 1.0 || inertia_scale != 1.0 || range != 0.0; }
};

/// The team with the mismatch applied. Throws std::invalid_argument when a scale is not positive
/// or range is outside [0, 1).
TeamModel mismatchedTeam(const TeamModel& team, const ModelMismatch& mismatch);

}  // namespace cotrans
