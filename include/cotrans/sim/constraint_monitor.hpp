// The hard constraints of the transport problem, checked on the plant against their true
// bounds (paper, Problem 1 and the sets X_i, U_i of Section 4): not the controllers' tightened
// ones (clearance, speed_margin). A run records here every constraint that the plant's state
// or the applied input violated, with its worst value and when; a run with any violation is
// never a green run (docs/outputs.md: summary.json `constraints`, exit code 4).
#pragma once

#include <string>
#include <vector>

namespace cotrans {

/// The kinds of hard constraints, by their summary.json names.
enum class ConstraintKind {
  kObstacleClearance,  ///< 1)-2): agent volumes A_i(q_i) and the object C_O clear of obstacles
  kAgentClearance,     ///< 3): volumes of different agents disjoint
  kJointPosition,      ///< q_i within its (eps-shrunk) joint limits; a floating base's pitch too
  kJointSpeed,         ///< |qdot_ik| <= velocity limit
  kArmSpeed,           ///< ||alpha_dot_i|| <= bound
  kInput,              ///< |u_ij| <= u_max,ij (the set U_i)
  kInputRate,          ///< |u_ij(t_j) - u_ij(t_{j-1})| <= h du_max,i (the set U_i)
  kSingularity,        ///< 6): |det(J_i J_i^T)| >= eps
  kObjectPitch,        ///< 4)-5): |theta_O| < pi/2 (the object's Euler-angle singularity)
  kTorque,             ///< |tau_ik| <= tau_bar_ik, tau_i = J_i^T u_i + tau_bar_i (the set U_i)
  kTorqueRate,         ///< |tau_dot_ik| <= tau_dot_bar_ik (the set U_i; jointInputs)
};

const char* constraintName(ConstraintKind k);

/// One hard constraint violated over a run: one row per constraint, agent and index.
struct ConstraintViolation {
  ConstraintKind kind = ConstraintKind::kObstacleClearance;
  int agent = 0;       ///< 1-based agent; 0: the object (obstacle clearance)
  int other = 0;       ///< obstacle clearance: 1-based obstacle; agent clearance: the other agent
  int index = -1;      ///< joint (0-based) or task row (0-based); -1 when not applicable
  bool upper = true;   ///< the bound is an upper bound (value <= bound); else a lower bound
  double bound = 0.0;  ///< the true bound
  double worst = 0.0;  ///< the value at its worst
  double worst_t = 0.0, first_t = 0.0, last_t = 0.0;  ///< s
  /// plant states (state constraints, the joint inputs) or sampling intervals (inputs) in breach
  long count = 0;
  /// how far beyond the bound the worst value was (>= 0)
  double excess() const { return upper ? worst - bound : bound - worst; }
};

/// Every hard constraint over a run.
struct ConstraintReport {
  /// A value breaches its bound when it is beyond it by more than tolerance * max(1, |bound|):
  /// the solvers' own accuracy (Ipopt relaxes bounds by 1e-8 relative).
  static constexpr double kTolerance = 1e-6;
  long states_checked = 0;     ///< plant states (every plant step and t = 0)
  long intervals_checked = 0;  ///< sampling intervals (the applied inputs)
  std::vector<ConstraintViolation> violations;

  bool allHeld() const { return violations.empty(); }
  /// true if `value` breaches `bound`
  static bool breached(double value, double bound, bool upper);
  /// Records one breach at time t (merged with the row of the same constraint, agent, other
  /// and index). Non-finite values count as breaches.
  void add(ConstraintKind kind, int agent, int other, int index, bool upper, double bound,
           double value, double t);
};

}  // namespace cotrans
