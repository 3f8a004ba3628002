// Validation of every sample a DDS process receives (docs/transport.md, "Validation"): pure
// functions on the decoded wire values (sizes and spans as they came off the wire), run before
// any conversion into the fixed-capacity message types of agent/messages.hpp. A sample from the
// network is never trusted: a bad one is dropped, counted per reason and logged once per reason.
// No DDS here, so unit tests and fuzzers feed these functions arbitrary structures.
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <map>
#include <optional>
#include <ostream>
#include <set>
#include <span>
#include <string>
#include <vector>

#include "cotrans/agent/messages.hpp"

namespace cotrans {

/// Why a received sample was dropped. The order is the order of AgentStatus::rejected and of
/// the wire's `rejected` sequence (docs/transport.md): append only.
enum class RejectReason : int {
  kMalformed = 0,   ///< the bytes do not decode as the topic's type
  kScenarioDigest,  ///< the sender runs another scenario (digest differs)
  kSender,          ///< sender id out of range for the topic
  kWriter,          ///< the sender id belongs to another writer (not the plant, not that agent)
  kSize,            ///< a sequence length or dimension does not match the scenario
  kNonFinite,       ///< a NaN or infinite number
  kValue,           ///< another out-of-range value (negative index or counter, unknown text)
  kConfiguration,   ///< the team configuration (epoch, live, passive) does not fit the team
};
inline constexpr int kRejectReasons = 8;
/// "malformed", "scenario_digest", "sender", "writer", "size", "non_finite", "value",
/// "configuration"
const char* toString(RejectReason r);
using RejectCounts = std::array<long, kRejectReasons>;

struct Rejection {
  RejectReason reason = RejectReason::kValue;
  std::string field;   ///< the offending field of the message ("q_hat", "nq", "sender")
  std::string detail;  ///< what is wrong, with the values
};

/// What a receiver expects of the team's samples: its own scenario's dimensions and digest.
struct TeamShape {
  std::uint64_t digest = 0;  ///< scenarioDigest of the receiver's scenario
  int m = 0;                 ///< task dimension
  std::vector<int> nq;       ///< joints of agent i (its robot)
  std::vector<int> nodes;    ///< nodes of agent i's predictions: its horizon + 1
  int agents() const { return static_cast<int>(nq.size()); }
  /// [q_1; qd_1; ...; q_N; qd_N]: sum of 2 nq_i
  int stateSize() const;
};

/// A decoded Prediction_ as it came off the wire (the spans point into the decoder's buffers).
struct PredictionWire {
  std::int32_t sender = 0;
  std::int64_t sequence = 0;
  std::int32_t sample = 0;
  double stamp = 0.0;
  std::uint32_t nq = 0, m = 0;
  std::span<const double> q_hat, qd_hat, x_o1, v_o1;
  std::uint64_t scenario_digest = 0;
  std::int32_t epoch = 0;  ///< the configuration (messages.hpp: ConfigurationTag)
  std::span<const std::int32_t> live, passive;
};

struct MeasuredStateWire {
  std::int32_t sample = 0;
  double stamp = 0.0;
  std::span<const double> x, u;
  std::span<const std::int32_t> applied;
  bool done = false;
  std::uint64_t scenario_digest = 0;
  std::span<const double> x_des;
  std::int64_t goal_id = 0;
};

/// A decoded Goal_ (the goal topic any node may write).
struct GoalWire {
  std::int64_t id = 0;
  std::span<const double> x_des;
};

/// AgentStatus_: every scalar and string in `fields` (its u, u_plan, rejected and the
/// configuration's lists left empty; fields.configuration.epoch set), the sequences as spans.
struct AgentStatusWire {
  AgentStatus fields;
  std::span<const double> u;
  std::span<const double> u_plan;  ///< node-major, m per planned input
  std::span<const std::int32_t> rejected;
  std::span<const std::int32_t> live, passive;  ///< the configuration's lists
};

/// The configuration check of a Prediction or AgentStatus from `sender` (docs/transport.md,
/// "Failover"): with a shape, epoch 0 with both lists empty (the scenario's team), or live and
/// passive listing every agent 0..N-1 exactly once, at least one live, passive ascending, no more
/// passive robots than the epoch (one death per epoch at most), epoch 0 only as the scenario's
/// team, and the sender live in it (a dead agent sends nothing). Without a shape: non-negative
/// epoch and entries, at most kMaxAgents entries. Reason kConfiguration.
std::optional<Rejection> validateConfiguration(std::int32_t epoch,
                                               std::span<const std::int32_t> live,
                                               std::span<const std::int32_t> passive, int sender,
                                               const TeamShape* shape);
/// The leader of a valid configuration: live[0], or agent 0 for the scenario's team.
int configurationLeader(std::span<const std::int32_t> live);

/// nullopt: the sample is valid for `shape`. With shape == nullptr (a reader that knows no
/// scenario) only what the conversion needs is checked: capacities, consistent lengths,
/// finiteness, non-negative indices. The digest is checked first, then the sender, the sizes,
/// finiteness and the remaining values.
std::optional<Rejection> validateSample(const PredictionWire& w, const TeamShape* shape);
std::optional<Rejection> validateSample(const MeasuredStateWire& w, const TeamShape* shape);
std::optional<Rejection> validateSample(const AgentStatusWire& w, const TeamShape* shape);
/// A Hello's digest is not checked here (a mismatch is what the receiver looks for): its
/// sender (-1 the plant, else an agent) and its text.
std::optional<Rejection> validateSample(const Hello& w, const TeamShape* shape);
/// A Goal: at most kMaxTask entries (the conversion's capacity), with or without a shape. What
/// the goal means (m finite values, its range, reachability, the obstacles) the plant checks
/// next and logs for every goal (checkGoal, problem layer).
std::optional<Rejection> validateSample(const GoalWire& w, const TeamShape* shape);

/// The message of a wire value that passed validateSample (with or without a shape); throws
/// std::invalid_argument when it does not fit the message's capacities.
Prediction toMessage(const PredictionWire& w);
MeasuredState toMessage(const MeasuredStateWire& w);
AgentStatus toMessage(const AgentStatusWire& w);
Goal toMessage(const GoalWire& w);

/// Which writer speaks for each sender id (the plant: -1). The first writer whose valid sample
/// claimed the id holds it; when every writer that held it is gone (lost its liveliness or
/// left: a killed process), the next writer takes it over (a restarted process); and an earlier
/// holder that is alive again takes it back, so a peer that spoke during a liveliness lapse of
/// the real one (a lease missed under load) loses the id as soon as the real one is back. Trust
/// on first use: without DDS Security a peer that joins before the real one can take its id
/// (docs/transport.md).
class SenderBinding {
 public:
  /// nullopt: `writer` speaks for `sender` now (the earliest alive holder, or a new holder when
  /// every earlier one is gone).
  std::optional<Rejection> check(int sender, std::uint64_t writer,
                                 const std::function<bool(std::uint64_t)>& gone);
  /// The writer that spoke for `sender` last.
  std::optional<std::uint64_t> writerOf(int sender) const;

 private:
  std::map<int, std::vector<std::uint64_t>> holders_;  ///< in the order they took the id
  std::map<int, std::uint64_t> current_;
};

/// Counts rejections per reason and logs the first one of each reason (per log) to `out`:
/// "<who>: dropped a sample on <topic> from <sender>: <field>: <detail> (reason <r>; further
/// ones counted only)".
class RejectLog {
 public:
  /// `agents`: the team size, to name senders (-1: unknown)
  RejectLog(std::string who, std::string topic, std::ostream* out, int agents = -1);
  void record(const Rejection& r, int sender);
  const RejectCounts& counts() const { return counts_; }
  long total() const;

 private:
  std::string who_, topic_;
  std::ostream* out_;
  int agents_ = -1;
  RejectCounts counts_{};
};

/// The sender of a topic whose samples name none (the goal topic: any node may write it).
inline constexpr int kAnySender = -1000000;
/// "agent 2" for sender 1, "the plant" for -1, "sender 7 (no agent)" when out of range, "a node
/// (...)" for kAnySender.
std::string senderName(int sender, int agents);

}  // namespace cotrans
