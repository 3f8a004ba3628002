// The team: agents, the object and the grasps (the plant's ground truth; see team.hpp).
#pragma once

#include <vector>

#include "cotrans/model/grasp.hpp"

namespace cotrans {

struct TeamModel {
  std::vector<RobotModel> robots;
  ObjectModel object;
  std::vector<Grasp> grasps;
  int agents() const { return static_cast<int>(robots.size()); }
  int m() const { return object.m(); }
  /// Offset of agent i's [q_i; qd_i] block in the stacked state.
  int stateOffset(int i) const;
  int nx() const;  ///< sum of 2 n_i
  int nu() const;  ///< sum of n_i (joint torques)
  int inputOffset(int i) const;
  /// Throws std::invalid_argument when sizes or task spaces disagree.
  void validate() const;
};

}  // namespace cotrans
