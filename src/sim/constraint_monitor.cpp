#include "cotrans/sim/constraint_monitor.hpp"

#include <algorithm>
#include <cmath>

namespace cotrans {

const char* constraintName(ConstraintKind k) {
  switch (k) {
    case ConstraintKind::kObstacleClearance:
      return "obstacle_clearance";
    case ConstraintKind::kAgentClearance:
      return "agent_clearance";
    case ConstraintKind::kJointPosition:
      return "joint_position";
    case ConstraintKind::kJointSpeed:
      return "joint_speed";
    case ConstraintKind::kArmSpeed:
      return "arm_speed";
    case ConstraintKind::kInput:
      return "input";
    case ConstraintKind::kInputRate:
      return "input_rate";
    case ConstraintKind::kSingularity:
      return "singularity";
    case ConstraintKind::kObjectPitch:
      return "object_pitch";
    case ConstraintKind::kTorque:
      return "torque";
    case ConstraintKind::kTorqueRate:
      return "torque_rate";
  }
  return "unknown";
}

bool ConstraintReport::breached(double value, double bound, bool upper) {
  if (!std::isfinite(value)) return true;
  const double tol = kTolerance * std::max(1.0, std::abs(bound));
  return upper ? value > bound + tol : value < bound - tol;
}

void ConstraintReport::add(ConstraintKind kind, int agent, int other, int index, bool upper,
                           double bound, double value, double t) {
  for (ConstraintViolation& v : violations) {
    if (v.kind != kind || v.agent != agent || v.other != other || v.index != index ||
        v.upper != upper)
      continue;
    ++v.count;
    v.first_t = std::min(v.first_t, t);
    v.last_t = std::max(v.last_t, t);
    const bool worse = !std::isfinite(value) || (upper ? value > v.worst : value < v.worst);
    if (worse && std::isfinite(v.worst)) {
      v.worst = value;
      v.worst_t = t;
    }
    return;
  }
  ConstraintViolation v;
  v.kind = kind;
  v.agent = agent;
  v.other = other;
  v.index = index;
  v.upper = upper;
  v.bound = bound;
  v.worst = value;
  v.worst_t = v.first_t = v.last_t = t;
  v.count = 1;
  violations.push_back(v);
}

}  // namespace cotrans
