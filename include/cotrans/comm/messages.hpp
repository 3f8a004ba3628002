// Plain message values exchanged between agents (paper, Section 4): after each solve an agent
// transmits its predicted q^, q^dot over the horizon; the leader also transmits the object's
// predicted pose x_O1 and velocity v_O1.
#pragma once

#include <map>
#include <optional>
#include <vector>

#include "cotrans/common/types.hpp"

namespace cotrans {

struct Prediction {
  int sender = 0;                           ///< agent index (0 = leader)
  long sequence = 0;                        ///< per-sender counter
  int sample = 0;                           ///< sampling instant j the prediction starts at
  double stamp = 0.0;                       ///< t_j in seconds
  std::vector<VecJ<double>> q_hat, qd_hat;  ///< nodes k = 0..N
  std::vector<VecT<double>> x_O, v_O;       ///< leader only: x_O1(q^_k), v_O1(q^_k, q^dot_k)
};

/// Where agents publish and read predictions. Implementations: in-process (here), DDS (later).
class PredictionChannel {
 public:
  virtual ~PredictionChannel() = default;
  virtual void publish(const Prediction& p) = 0;
  /// The newest prediction of `sender`, if any arrived.
  virtual std::optional<Prediction> latest(int sender) const = 0;
};

/// Perfect, instantaneous communication (the paper's Assumption 2).
class InProcessChannel final : public PredictionChannel {
 public:
  void publish(const Prediction& p) override { last_[p.sender] = p; }
  std::optional<Prediction> latest(int sender) const override {
    const auto it = last_.find(sender);
    if (it == last_.end()) return std::nullopt;
    return it->second;
  }

 private:
  std::map<int, Prediction> last_;
};

}  // namespace cotrans
