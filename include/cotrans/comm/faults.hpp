// The network faults a transport can be run under (docs/transport.md, "Fault model"): delay,
// drop probability, duplicated and reordered messages, applied by the sender to every message it
// hands to the transport, from a seeded generator (each sender its own stream), so a run with
// the same seed injects the same faults. Departs on purpose from the paper's Assumption 2
// (perfect, instantaneous communication).
#pragma once

#include <cstdint>
#include <deque>
#include <limits>
#include <optional>
#include <random>
#include <stdexcept>
#include <string>
#include <utility>

namespace cotrans {

struct FaultModel {
  std::uint32_t seed = 1;  ///< the generator's seed (sender i draws from seed + 7919 i)
  double drop = 0.0;       ///< probability a message is never sent
  double delay_s = 0.0;    ///< every message leaves this much later [s]
  double duplicate = 0.0;  ///< probability a message is sent twice
  double reorder = 0.0;    ///< probability a message is held back and sent after the next one
  bool any() const { return drop > 0 || delay_s > 0 || duplicate > 0 || reorder > 0; }
  /// Throws std::invalid_argument naming the field when a probability is outside [0, 1] or the
  /// delay is negative.
  void validate() const {
    auto prob = [](double p, const char* name) {
      if (!(p >= 0.0 && p <= 1.0))
        throw std::invalid_argument(std::string("faults: ") + name +
                                    ": probability in [0, 1] "
                                    "expected, got " +
                                    std::to_string(p));
    };
    prob(drop, "drop");
    prob(duplicate, "duplicate");
    prob(reorder, "reorder");
    if (!(delay_s >= 0.0))
      throw std::invalid_argument("faults: delay: non-negative seconds expected, got " +
                                  std::to_string(delay_s));
  }
};

/// A seeded stall of one agent's computation, in simulated time (docs/transport.md, "The stall
/// fault"): at the sampling instants t_j in [at_s, at_s + for_s) no new input of the agent
/// reaches the plant (the plant applies its kept plan, then brakes) and it sends no prediction;
/// from the first instant after, it runs again on the newest measurement. With factor > 1
/// (paced DDS runs only) the agent computes during the stall but each solve takes `factor`
/// times longer in wall-clock time, so its inputs miss the plant's deadlines for real.
struct StallFault {
  int agent = -1;       ///< 0-based agent index; -1: no stall
  double at_s = 0.0;    ///< the stall starts at this simulated time [s]
  double for_s = 0.0;   ///< and lasts this long [s]
  double factor = 1.0;  ///< 1: inputs late for the whole stall; > 1: solves this much slower
  bool any() const { return agent >= 0 && for_s > 0.0; }
  /// Whether the sampling instant at simulated time t falls in the stall (within 1e-9 s, so
  /// that t_j = j h computed in floating point is not pushed out of an interval it starts).
  bool covers(int i, double t) const {
    return any() && i == agent && t >= at_s - 1e-9 && t < at_s + for_s - 1e-9;
  }
  /// Throws std::invalid_argument naming the field when the agent is not one of `agents`, a
  /// time is negative or not finite, or the factor is below 1.
  void validate(int agents) const {
    if (agent < 0) return;
    if (agent >= agents)
      throw std::invalid_argument("--stall-agent: 1.." + std::to_string(agents) +
                                  " expected, got " + std::to_string(agent + 1));
    if (!(at_s >= 0.0 && at_s < 1e300))
      throw std::invalid_argument("--stall-at: non-negative simulated seconds expected");
    if (!(for_s > 0.0 && for_s < 1e300))
      throw std::invalid_argument("--stall-for: positive simulated seconds expected");
    if (!(factor >= 1.0 && factor < 1e300))
      throw std::invalid_argument("--stall-factor: a factor of at least 1 expected");
  }
};

/// The kill fault of the in-process closed loop (`cotrans run --kill-agent K --kill-at T
/// [--restart-at R]`; over DDS the victim process raises SIGKILL instead): agent K's computation
/// dies at the first sampling instant with t >= T, and the team fails over to the next agent by
/// priority (docs/transport.md, "Failover"); at the first instant with t >= R it restarts and
/// rejoins as the lowest-priority follower.
struct KillFault {
  int agent = -1;                                                 ///< 0-based; -1: no kill
  double at_s = 0.0;                                              ///< simulated time of the kill
  double restart_at_s = std::numeric_limits<double>::infinity();  ///< of the restart (inf: never)
  bool any() const { return agent >= 0; }
  bool restarts() const { return any() && restart_at_s < 1e300; }
  /// Whether agent i's computation is dead at the sampling instant at simulated time t (within
  /// 1e-9 s, as StallFault::covers).
  bool dead(int i, double t) const {
    return any() && i == agent && t >= at_s - 1e-9 && !(t >= restart_at_s - 1e-9);
  }
  /// Throws std::invalid_argument naming the option when the agent is not one of `agents`, a
  /// time is negative or not finite, or the restart is not after the kill.
  void validate(int agents) const {
    if (agent < 0) return;
    if (agent >= agents)
      throw std::invalid_argument("--kill-agent: 1.." + std::to_string(agents) + " expected, got " +
                                  std::to_string(agent + 1));
    if (!(at_s >= 0.0 && at_s < 1e300))
      throw std::invalid_argument("--kill-at: non-negative simulated seconds expected");
    if (!(restart_at_s > at_s))
      throw std::invalid_argument("--restart-at: a simulated time after --kill-at expected");
  }
};

/// Counts of what a FaultyOutbox did.
struct FaultCounts {
  int sent = 0, dropped = 0, delayed = 0, duplicated = 0, reordered = 0;
};

/// A sender's queue that applies a FaultModel: send() decides a message's fate, flush() hands
/// the messages that are due to the transport, oldest due first.
template <class T>
class FaultyOutbox {
 public:
  /// A held-back (reordered) message leaves at the latest this long after it was due [s].
  static constexpr double kMaxHoldBack = 0.5;

  FaultyOutbox(const FaultModel& f, int sender)
      : f_(f), rng_(f.seed + 7919u * static_cast<std::uint32_t>(sender)) {}

  void send(const T& msg, double now) {
    ++counts_.sent;
    const double due = now + f_.delay_s;
    // draw every number each time, so one fault's setting does not shift the others' draws
    const bool drop = uniform_(rng_) < f_.drop;
    const bool dup = uniform_(rng_) < f_.duplicate;
    const bool hold = uniform_(rng_) < f_.reorder;
    if (drop) {
      ++counts_.dropped;
      return;
    }
    if (f_.delay_s > 0) ++counts_.delayed;
    const std::optional<std::pair<double, T>> held = std::exchange(held_, std::nullopt);
    if (hold && !held) {
      ++counts_.reordered;
      held_ = std::make_pair(due, msg);
    } else {
      enqueue(due, msg);
    }
    if (dup) {
      ++counts_.duplicated;
      enqueue(due, msg);
    }
    if (held) enqueue(due, held->second);  // behind the newer one
  }

  template <class Write>
  void flush(double now, Write&& write) {
    if (held_ && now >= held_->first + kMaxHoldBack) {
      enqueue(held_->first, held_->second);
      held_.reset();
    }
    while (!queue_.empty() && queue_.front().first <= now) {
      write(queue_.front().second);
      queue_.pop_front();
    }
  }
  /// The counts so far; `takeCounts` returns them and starts again from zero.
  const FaultCounts& counts() const { return counts_; }
  FaultCounts takeCounts() { return std::exchange(counts_, FaultCounts{}); }

 private:
  void enqueue(double due, const T& msg) {
    auto it = queue_.end();
    while (it != queue_.begin() && std::prev(it)->first > due) --it;
    queue_.insert(it, std::make_pair(due, msg));
  }

  FaultModel f_;
  std::mt19937 rng_;
  std::uniform_real_distribution<double> uniform_{0.0, 1.0};
  std::deque<std::pair<double, T>> queue_;
  std::optional<std::pair<double, T>> held_;
  FaultCounts counts_;
};

}  // namespace cotrans
