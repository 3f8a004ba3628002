// The plant side's copy of one agent's last plan (docs/transport.md, "The plan keeper"): every
// input an agent sends comes with the inputs u_0..u_{K-1} of the plan it solved at that instant
// (K <= N, the horizon). When the agent's input for a later instant is late or missing, the
// plant applies the plan's input for that instant, u_{j-s} for a plan made at instant s, while
// the plan lasts: each planned input satisfied the agent's constraints (obstacles, the other
// agents' predictions, its joint, speed and input bounds) when it was computed, and applied in
// sequence they keep its input-rate bound. Only when the plan has run out does the plant brake
// (agent/fallback.hpp: brakingInput), without a plan.
#pragma once

#include <vector>

#include "cotrans/common/types.hpp"

namespace cotrans {

class PlanKeeper {
 public:
  /// Keeps the plan made at instant `sample` (inputs for sample, sample + 1, ...) when it is
  /// newer than the one kept; an older or equally old plan is ignored. Returns whether it was
  /// kept. An empty plan (the agent had none: it braked) replaces an older one and leaves
  /// nothing to apply.
  bool keep(int sample, std::vector<VecT<double>> inputs);
  /// The kept plan's input for instant j, shifted by the instants elapsed since it was made:
  /// u_{j-s}; nullptr before the plan (j < s), after it ran out (j - s >= K) or with none.
  const VecT<double>* inputAt(int j) const;
  /// Instants of the plan left from instant j on (0 when it ran out or there is none).
  int remaining(int j) const;
  /// The instant the kept plan was made at (-1: none).
  int sample() const { return sample_; }
  /// Forgets the plan.
  void clear();

 private:
  int sample_ = -1;
  std::vector<VecT<double>> inputs_;
};

/// Flattens planned inputs node-major ([u_0; u_1; ...], m each) for the wire, and back; a
/// length that is not a whole number of inputs of dimension m throws std::invalid_argument.
std::vector<double> flattenInputs(const std::vector<VecT<double>>& inputs);
std::vector<VecT<double>> unflattenInputs(const std::vector<double>& flat, int m);

}  // namespace cotrans
