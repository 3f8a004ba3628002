#include "cotrans/comm/validation.hpp"

#include <cmath>
#include <cstdio>
#include <cstring>
#include <sstream>
#include <stdexcept>
#include <type_traits>
#include <utility>

#include "cotrans/agent/run_stats.hpp"
#include "cotrans/solver/nlp.hpp"

namespace cotrans {

namespace {

// bounds a reader without a scenario still enforces (dynamic vectors, strings)
constexpr std::size_t kMaxStateEntries = 4096;
constexpr std::size_t kMaxInputEntries = 1024;
constexpr std::size_t kMaxGoalEntries = kMaxTask;  // a goal pose: at most the task's dimension
constexpr std::size_t kMaxNodes = 10001;
constexpr std::size_t kMaxStatusText = 32;
constexpr std::size_t kMaxHelloText = 4096;
constexpr std::size_t kMaxConfigurationEntries = 64;  // live + passive without a scenario

// "{}" takes the next argument, "{:...x}" the next one in hex (0x...): the few formats used here
void formatTo(std::ostringstream& os, const char* f) {
  os << f;
}
template <class A, class... R>
void formatTo(std::ostringstream& os, const char* f, const A& a, const R&... rest) {
  const char* open = std::strchr(f, '{');
  const char* close = open ? std::strchr(open, '}') : nullptr;
  if (!close) {
    os << f;
    return;
  }
  os.write(f, open - f);
  const std::string spec(open + 1, close);
  if (spec.find('x') != std::string::npos) {
    if constexpr (std::is_integral_v<A>) {
      char b[32];
      std::snprintf(b, sizeof b, "0x%0*llx", spec.find("018") != std::string::npos ? 16 : 1,
                    static_cast<unsigned long long>(a));
      os << b;
    } else {
      os << a;
    }
  } else {
    os << a;
  }
  formatTo(os, close + 1, rest...);
}
template <class... A>
std::string format(const char* f, const A&... a) {
  std::ostringstream os;
  os.precision(17);
  formatTo(os, f, a...);
  return os.str();
}

Rejection reject(RejectReason r, std::string field, std::string detail) {
  return Rejection{r, std::move(field), std::move(detail)};
}

std::optional<Rejection> digestCheck(std::uint64_t got, const TeamShape* shape) {
  if (!shape || got == shape->digest) return std::nullopt;
  return reject(RejectReason::kScenarioDigest, "scenario_digest",
                format("{:#018x}, this process runs {:#018x}", got, shape->digest));
}

std::optional<Rejection> finiteCheck(std::span<const double> v, const char* field) {
  for (std::size_t k = 0; k < v.size(); ++k)
    if (!std::isfinite(v[k]))
      return reject(RejectReason::kNonFinite, field, format("entry {} is {}", k, v[k]));
  return std::nullopt;
}

std::optional<Rejection> finiteCheck(double v, const char* field) {
  if (std::isfinite(v)) return std::nullopt;
  return reject(RejectReason::kNonFinite, field, format("{}", v));
}

std::optional<Rejection> sizeIs(std::size_t got, std::size_t want, const char* field,
                                const std::string& why) {
  if (got == want) return std::nullopt;
  return reject(RejectReason::kSize, field, format("{} entries, {} expected ({})", got, want, why));
}

std::optional<Rejection> nonNegative(long long v, const char* field) {
  if (v >= 0) return std::nullopt;
  return reject(RejectReason::kValue, field, format("{} is negative", v));
}

// text that is printable ASCII and short (it goes into logs and CSV files)
std::optional<Rejection> textCheck(const std::string& s, const char* field, std::size_t max) {
  if (s.size() > max)
    return reject(RejectReason::kValue, field,
                  format("{} characters, at most {} expected", s.size(), max));
  for (unsigned char c : s)
    if (c < 0x20 || c > 0x7e)
      return reject(RejectReason::kValue, field,
                    format("character {:#04x} is not printable ASCII", c));
  return std::nullopt;
}

#define COTRANS_RETURN_IF(expr) \
  if (auto r_ = (expr)) return r_

}  // namespace

const char* toString(RejectReason r) {
  switch (r) {
    case RejectReason::kMalformed:
      return "malformed";
    case RejectReason::kScenarioDigest:
      return "scenario_digest";
    case RejectReason::kSender:
      return "sender";
    case RejectReason::kWriter:
      return "writer";
    case RejectReason::kSize:
      return "size";
    case RejectReason::kNonFinite:
      return "non_finite";
    case RejectReason::kValue:
      return "value";
    case RejectReason::kConfiguration:
      return "configuration";
  }
  return "unknown";
}

int TeamShape::stateSize() const {
  int n = 0;
  for (int q : nq) n += 2 * q;
  return n;
}

std::string senderName(int sender, int agents) {
  if (sender == kAnySender) return "a node (the topic names no sender)";
  if (sender == -1) return "the plant";
  if (sender >= 0 && (agents < 0 || sender < agents)) return "agent " + std::to_string(sender + 1);
  return "sender " + std::to_string(sender) + " (no agent)";
}

int configurationLeader(std::span<const std::int32_t> live) {
  return live.empty() ? 0 : live.front();
}

std::optional<Rejection> validateConfiguration(std::int32_t epoch,
                                               std::span<const std::int32_t> live,
                                               std::span<const std::int32_t> passive, int sender,
                                               const TeamShape* shape) {
  const auto bad = [](const char* field, std::string detail) {
    return reject(RejectReason::kConfiguration, field, std::move(detail));
  };
  if (epoch < 0) return bad("epoch", format("{} is negative", epoch));
  if (!shape) {
    if (live.size() + passive.size() > kMaxConfigurationEntries)
      return bad("live", format("{} live and {} passive entries, at most {} expected", live.size(),
                                passive.size(), kMaxConfigurationEntries));
    for (std::int32_t v : live)
      if (v < 0) return bad("live", format("entry {} is negative", v));
    for (std::int32_t v : passive)
      if (v < 0) return bad("passive", format("entry {} is negative", v));
    return std::nullopt;
  }
  if (epoch == 0 && live.empty() && passive.empty()) return std::nullopt;  // the scenario's team
  const int N = shape->agents();
  const auto list = [&] {
    std::ostringstream t;
    t << "live";
    for (std::int32_t v : live) t << ' ' << v;
    t << ", passive";
    for (std::int32_t v : passive) t << ' ' << v;
    return t.str();
  };
  if (live.size() + passive.size() != static_cast<std::size_t>(N))
    return bad("live", format("{}: {} entries, every one of the {} agents once expected", list(),
                              live.size() + passive.size(), N));
  if (live.empty()) return bad("live", format("{}: no live agent", list()));
  std::vector<char> seen(static_cast<std::size_t>(N), 0);
  for (const auto& [field, l] :
       {std::pair<const char*, std::span<const std::int32_t>>{"live", live}, {"passive", passive}})
    for (std::int32_t v : l) {
      if (v < 0 || v >= N)
        return bad(field, format("{}: agent {} is not one of 0..{}", list(), v, N - 1));
      if (seen[static_cast<std::size_t>(v)]++)
        return bad(field, format("{}: agent {} listed twice", list(), v));
    }
  for (std::size_t k = 1; k < passive.size(); ++k)
    if (passive[k] < passive[k - 1]) return bad("passive", format("{}: not ascending", list()));
  if (passive.size() > static_cast<std::size_t>(epoch))
    return bad("passive", format("{}: {} passive robots at epoch {} (one death per epoch at most)",
                                 list(), passive.size(), epoch));
  if (epoch == 0)
    for (std::size_t k = 0; k < live.size(); ++k)
      if (live[k] != static_cast<std::int32_t>(k))
        return bad("live",
                   format("{}: epoch 0 is the scenario's team 0..{} in order", list(), N - 1));
  bool live_sender = false;
  for (std::int32_t v : live) live_sender = live_sender || v == sender;
  if (!live_sender)
    return bad("live", format("{}: the sender {} is not live in it", list(), sender));
  return std::nullopt;
}

std::optional<Rejection> validateSample(const PredictionWire& w, const TeamShape* shape) {
  COTRANS_RETURN_IF(digestCheck(w.scenario_digest, shape));
  if (w.sender < 0 || (shape && w.sender >= shape->agents()))
    return reject(RejectReason::kSender, "sender",
                  shape ? format("{}, 0..{} expected", w.sender, shape->agents() - 1)
                        : format("{} is negative", w.sender));
  COTRANS_RETURN_IF(validateConfiguration(w.epoch, w.live, w.passive, w.sender, shape));
  // the configuration's leader sends the object's plan (after a failover another agent than 0)
  const bool leader = w.sender == configurationLeader(w.live);
  if (shape) {
    const auto i = static_cast<std::size_t>(w.sender);
    const auto nq = static_cast<std::uint32_t>(shape->nq[i]);
    const auto nodes = static_cast<std::size_t>(shape->nodes[i]);
    const std::string who = senderName(w.sender, shape->agents());
    if (w.nq != nq)
      return reject(RejectReason::kSize, "nq", format("{}, {} has {} joints", w.nq, who, nq));
    const auto m = leader ? static_cast<std::uint32_t>(shape->m) : 0u;
    if (w.m != m)
      return reject(RejectReason::kSize, "m",
                    format("{}, {} expected ({})", w.m, m,
                           leader ? "the task dimension: the configuration's leader"
                                  : "a follower sends no x_o1"));
    const std::string per = format("{} nodes of {}", nodes, nq);
    COTRANS_RETURN_IF(sizeIs(w.q_hat.size(), nodes * nq, "q_hat", per));
    COTRANS_RETURN_IF(sizeIs(w.qd_hat.size(), nodes * nq, "qd_hat", per));
    const std::string perm = format("{} nodes of {}", nodes, m);
    COTRANS_RETURN_IF(sizeIs(w.x_o1.size(), nodes * m, "x_o1", perm));
    COTRANS_RETURN_IF(sizeIs(w.v_o1.size(), nodes * m, "v_o1", perm));
  } else {
    if (w.nq < 1 || w.nq > static_cast<std::uint32_t>(kMaxJoints))
      return reject(RejectReason::kSize, "nq", format("{}, 1..{} expected", w.nq, kMaxJoints));
    if (w.m > static_cast<std::uint32_t>(kMaxTask))
      return reject(RejectReason::kSize, "m", format("{}, 0..{} expected", w.m, kMaxTask));
    if (w.q_hat.size() % w.nq != 0 || w.q_hat.size() / w.nq > kMaxNodes)
      return reject(RejectReason::kSize, "q_hat",
                    format("{} entries, whole nodes of nq = {} expected", w.q_hat.size(), w.nq));
    const std::size_t nodes = w.q_hat.size() / w.nq;
    COTRANS_RETURN_IF(sizeIs(w.qd_hat.size(), w.q_hat.size(), "qd_hat", "as many as q_hat"));
    const std::string perm = format("{} nodes of m = {}", nodes, w.m);
    COTRANS_RETURN_IF(sizeIs(w.x_o1.size(), nodes * w.m, "x_o1", perm));
    COTRANS_RETURN_IF(sizeIs(w.v_o1.size(), nodes * w.m, "v_o1", perm));
  }
  COTRANS_RETURN_IF(finiteCheck(w.stamp, "stamp"));
  COTRANS_RETURN_IF(finiteCheck(w.q_hat, "q_hat"));
  COTRANS_RETURN_IF(finiteCheck(w.qd_hat, "qd_hat"));
  COTRANS_RETURN_IF(finiteCheck(w.x_o1, "x_o1"));
  COTRANS_RETURN_IF(finiteCheck(w.v_o1, "v_o1"));
  COTRANS_RETURN_IF(nonNegative(w.sequence, "sequence_number"));
  COTRANS_RETURN_IF(nonNegative(w.sample, "sample"));
  if (w.stamp < 0) return reject(RejectReason::kValue, "stamp", format("{} < 0", w.stamp));
  return std::nullopt;
}

std::optional<Rejection> validateSample(const MeasuredStateWire& w, const TeamShape* shape) {
  COTRANS_RETURN_IF(digestCheck(w.scenario_digest, shape));
  if (shape) {
    const auto nx = static_cast<std::size_t>(shape->stateSize());
    const auto nu = static_cast<std::size_t>(shape->agents() * shape->m);
    // the final `done` message may leave x and u empty
    const bool empty_done = w.done && w.x.empty();
    if (!empty_done) COTRANS_RETURN_IF(sizeIs(w.x.size(), nx, "x", "[q_i; qd_i] of every agent"));
    if (!(w.done && w.u.empty())) COTRANS_RETURN_IF(sizeIs(w.u.size(), nu, "u", "m per agent"));
    if (!w.applied.empty())
      COTRANS_RETURN_IF(sizeIs(w.applied.size(), static_cast<std::size_t>(shape->agents()),
                               "applied", "one per agent, or none"));
    if (!(w.done && w.x_des.empty()))
      COTRANS_RETURN_IF(sizeIs(w.x_des.size(), static_cast<std::size_t>(shape->m), "x_des",
                               "the task dimension m"));
  } else {
    if (w.x_des.size() > kMaxGoalEntries)
      return reject(RejectReason::kSize, "x_des",
                    format("{} entries, at most {}", w.x_des.size(), kMaxGoalEntries));
    if (w.x.size() > kMaxStateEntries)
      return reject(RejectReason::kSize, "x",
                    format("{} entries, at most {}", w.x.size(), kMaxStateEntries));
    if (w.u.size() > kMaxInputEntries)
      return reject(RejectReason::kSize, "u",
                    format("{} entries, at most {}", w.u.size(), kMaxInputEntries));
    if (w.applied.size() > kMaxInputEntries)
      return reject(RejectReason::kSize, "applied",
                    format("{} entries, at most {}", w.applied.size(), kMaxInputEntries));
  }
  COTRANS_RETURN_IF(finiteCheck(w.stamp, "stamp"));
  COTRANS_RETURN_IF(finiteCheck(w.x, "x"));
  COTRANS_RETURN_IF(finiteCheck(w.u, "u"));
  COTRANS_RETURN_IF(finiteCheck(w.x_des, "x_des"));
  COTRANS_RETURN_IF(nonNegative(w.sample, "sample"));
  for (std::size_t k = 0; k < w.applied.size(); ++k)
    if (w.applied[k] < 0 || w.applied[k] > 4)
      return reject(RejectReason::kValue, "applied",
                    format("entry {} is {}, 0..4 expected", k, w.applied[k]));
  if (w.stamp < 0) return reject(RejectReason::kValue, "stamp", format("{} < 0", w.stamp));
  return std::nullopt;
}

std::optional<Rejection> validateSample(const AgentStatusWire& w, const TeamShape* shape) {
  const AgentStatus& s = w.fields;
  COTRANS_RETURN_IF(digestCheck(s.scenario_digest, shape));
  if (s.sender < 0 || (shape && s.sender >= shape->agents()))
    return reject(RejectReason::kSender, "sender",
                  shape ? format("{}, 0..{} expected", s.sender, shape->agents() - 1)
                        : format("{} is negative", s.sender));
  COTRANS_RETURN_IF(
      validateConfiguration(s.configuration.epoch, w.live, w.passive, s.sender, shape));
  if (shape) {
    COTRANS_RETURN_IF(
        sizeIs(w.u.size(), static_cast<std::size_t>(shape->m), "u", "the task dimension m"));
    // the plan: whole inputs of dimension m, at most the sender's horizon N of them
    const auto m = static_cast<std::size_t>(shape->m);
    const auto horizon =
        static_cast<std::size_t>(shape->nodes[static_cast<std::size_t>(s.sender)] - 1);
    if (w.u_plan.size() % m != 0 || w.u_plan.size() > horizon * m)
      return reject(RejectReason::kSize, "u_plan",
                    format("{} entries, a multiple of m = {} and at most N m = {} expected",
                           w.u_plan.size(), m, horizon * m));
  } else {
    if (w.u.size() > static_cast<std::size_t>(kMaxTask))
      return reject(RejectReason::kSize, "u",
                    format("{} entries, at most {}", w.u.size(), kMaxTask));
    if (w.u_plan.size() > (kMaxNodes - 1) * w.u.size() ||
        (!w.u.empty() && w.u_plan.size() % w.u.size() != 0))
      return reject(RejectReason::kSize, "u_plan",
                    format("{} entries, a multiple of the {} of u and at most {} inputs expected",
                           w.u_plan.size(), w.u.size(), kMaxNodes - 1));
  }
  if (w.rejected.size() > static_cast<std::size_t>(kRejectReasons))
    return reject(RejectReason::kSize, "rejected",
                  format("{} entries, at most {} reasons", w.rejected.size(), kRejectReasons));
  COTRANS_RETURN_IF(finiteCheck(s.stamp, "stamp"));
  COTRANS_RETURN_IF(finiteCheck(w.u, "u"));
  COTRANS_RETURN_IF(finiteCheck(w.u_plan, "u_plan"));
  COTRANS_RETURN_IF(finiteCheck(s.solve_ms, "solve_ms"));
  COTRANS_RETURN_IF(finiteCheck(s.preparation_ms, "preparation_ms"));
  COTRANS_RETURN_IF(finiteCheck(s.feedback_ms, "feedback_ms"));
  COTRANS_RETURN_IF(finiteCheck(s.tracking_residual, "tracking_residual"));
  COTRANS_RETURN_IF(nonNegative(s.sample, "sample"));
  if (s.stamp < 0) return reject(RejectReason::kValue, "stamp", format("{} < 0", s.stamp));
  const std::pair<double, const char*> nonneg_d[] = {{s.solve_ms, "solve_ms"},
                                                     {s.preparation_ms, "preparation_ms"},
                                                     {s.feedback_ms, "feedback_ms"},
                                                     {s.tracking_residual, "tracking_residual"}};
  for (const auto& [v, f] : nonneg_d)
    if (v < 0) return reject(RejectReason::kValue, f, format("{} < 0", v));
  const std::pair<int, const char*> counters[] = {{s.iterations, "iterations"},
                                                  {s.stale_predictions, "stale_predictions"},
                                                  {s.missing_predictions, "missing_predictions"},
                                                  {s.sent, "sent"},
                                                  {s.dropped, "dropped"},
                                                  {s.delayed, "delayed"},
                                                  {s.duplicated, "duplicated"},
                                                  {s.reordered, "reordered"},
                                                  {s.duplicates_ignored, "duplicates_ignored"},
                                                  {s.out_of_order_ignored, "out_of_order_ignored"}};
  for (const auto& [v, f] : counters) COTRANS_RETURN_IF(nonNegative(v, f));
  for (std::int32_t v : w.rejected) COTRANS_RETURN_IF(nonNegative(v, "rejected"));
  COTRANS_RETURN_IF(textCheck(s.solver_status, "solver_status", kMaxStatusText));
  COTRANS_RETURN_IF(textCheck(s.fallback, "fallback", kMaxStatusText));
  if (!shape) return std::nullopt;
  // the plant files these as they are: only the values an agent sends
  if (!solveStatusFromString(s.solver_status))
    return reject(RejectReason::kValue, "solver_status",
                  "\"" + s.solver_status + "\" is not a solver status");
  // an agent's own input: its solve, a fallback of its controller, or the team's hold
  const std::optional<InputSource> source = inputSourceFromString(s.fallback);
  const bool known = source && fromAgent(*source);
  if (!known)
    return reject(RejectReason::kValue, "fallback", "\"" + s.fallback + "\" is not a fallback");
  return std::nullopt;
}

std::optional<Rejection> validateSample(const Hello& w, const TeamShape* shape) {
  if (w.sender < -1 || (shape && w.sender >= shape->agents()))
    return reject(
        RejectReason::kSender, "sender",
        shape ? format("{}, -1 (the plant) or 0..{} expected", w.sender, shape->agents() - 1)
              : format("{}, -1 (the plant) or an agent expected", w.sender));
  COTRANS_RETURN_IF(textCheck(w.scenario, "scenario", kMaxHelloText));
  COTRANS_RETURN_IF(textCheck(w.source, "source", kMaxHelloText));
  return std::nullopt;
}

std::optional<Rejection> validateSample(const GoalWire& w, const TeamShape* /*shape*/) {
  // only what the conversion needs: the plant judges each goal itself (checkGoal) and logs
  // every refusal with the goal's id
  if (w.x_des.size() > kMaxGoalEntries)
    return reject(RejectReason::kSize, "x_des",
                  format("{} entries, at most {}", w.x_des.size(), kMaxGoalEntries));
  return std::nullopt;
}

Goal toMessage(const GoalWire& w) {
  if (auto r = validateSample(w, nullptr))
    throw std::invalid_argument("Goal: " + r->field + ": " + r->detail);
  return Goal{w.id, std::vector<double>(w.x_des.begin(), w.x_des.end())};
}

Prediction toMessage(const PredictionWire& w) {
  if (auto r = validateSample(w, nullptr))
    throw std::invalid_argument("Prediction: " + r->field + ": " + r->detail);
  Prediction p;
  p.sender = w.sender;
  p.sequence = w.sequence;
  p.sample = w.sample;
  p.stamp = w.stamp;
  p.scenario_digest = w.scenario_digest;
  p.configuration.epoch = w.epoch;
  p.configuration.live.assign(w.live.begin(), w.live.end());
  p.configuration.passive.assign(w.passive.begin(), w.passive.end());
  const auto nq = static_cast<Eigen::Index>(w.nq);
  const std::size_t nodes = w.q_hat.size() / w.nq;
  for (std::size_t k = 0; k < nodes; ++k) {
    p.q_hat.push_back(Eigen::Map<const Eigen::VectorXd>(w.q_hat.data() + k * w.nq, nq));
    p.qd_hat.push_back(Eigen::Map<const Eigen::VectorXd>(w.qd_hat.data() + k * w.nq, nq));
    if (w.m > 0) {
      const auto m = static_cast<Eigen::Index>(w.m);
      p.x_O.push_back(Eigen::Map<const Eigen::VectorXd>(w.x_o1.data() + k * w.m, m));
      p.v_O.push_back(Eigen::Map<const Eigen::VectorXd>(w.v_o1.data() + k * w.m, m));
    }
  }
  return p;
}

MeasuredState toMessage(const MeasuredStateWire& w) {
  if (auto r = validateSample(w, nullptr))
    throw std::invalid_argument("MeasuredState: " + r->field + ": " + r->detail);
  MeasuredState s;
  s.sample = w.sample;
  s.stamp = w.stamp;
  s.x = Eigen::Map<const Eigen::VectorXd>(w.x.data(), static_cast<Eigen::Index>(w.x.size()));
  s.u = Eigen::Map<const Eigen::VectorXd>(w.u.data(), static_cast<Eigen::Index>(w.u.size()));
  s.applied.assign(w.applied.begin(), w.applied.end());
  s.done = w.done;
  s.scenario_digest = w.scenario_digest;
  s.x_des =
      Eigen::Map<const Eigen::VectorXd>(w.x_des.data(), static_cast<Eigen::Index>(w.x_des.size()));
  s.goal_id = w.goal_id;
  return s;
}

AgentStatus toMessage(const AgentStatusWire& w) {
  if (auto r = validateSample(w, nullptr))
    throw std::invalid_argument("AgentStatus: " + r->field + ": " + r->detail);
  AgentStatus s = w.fields;
  s.u = Eigen::Map<const Eigen::VectorXd>(w.u.data(), static_cast<Eigen::Index>(w.u.size()));
  s.u_plan.clear();
  for (std::size_t k = 0; k + w.u.size() <= w.u_plan.size() && !w.u.empty(); k += w.u.size())
    s.u_plan.push_back(Eigen::Map<const Eigen::VectorXd>(w.u_plan.data() + k,
                                                         static_cast<Eigen::Index>(w.u.size())));
  s.rejected.assign(w.rejected.begin(), w.rejected.end());
  s.configuration.live.assign(w.live.begin(), w.live.end());
  s.configuration.passive.assign(w.passive.begin(), w.passive.end());
  return s;
}

std::optional<Rejection> SenderBinding::check(int sender, std::uint64_t writer,
                                              const std::function<bool(std::uint64_t)>& gone) {
  std::vector<std::uint64_t>& holders = holders_[sender];
  // the earliest holder that is not gone speaks for the id
  for (std::uint64_t h : holders) {
    if (gone && gone(h) && h != writer) continue;
    if (h == writer) {
      current_[sender] = writer;
      return std::nullopt;
    }
    return reject(RejectReason::kWriter, "sender",
                  format("{} is another writer's (writer {:#x}, not {:#x})", sender, h, writer));
  }
  holders.push_back(writer);  // a free id, or every holder gone
  current_[sender] = writer;
  return std::nullopt;
}

std::optional<std::uint64_t> SenderBinding::writerOf(int sender) const {
  const auto it = current_.find(sender);
  if (it == current_.end()) return std::nullopt;
  return it->second;
}

RejectLog::RejectLog(std::string who, std::string topic, std::ostream* out, int agents)
    : who_(std::move(who)), topic_(std::move(topic)), out_(out), agents_(agents) {}

void RejectLog::record(const Rejection& r, int sender) {
  const auto k = static_cast<std::size_t>(r.reason);
  if (k >= counts_.size()) return;
  if (counts_[k]++ > 0 || !out_) return;
  // one write: the processes of a team share a terminal
  const std::string line = who_ + ": dropped a sample on " + topic_ +
                           " (claimed sender: " + senderName(sender, agents_) + "): " + r.field +
                           ": " + r.detail + " (reason " + toString(r.reason) +
                           "; further ones counted only)\n";
  *out_ << line << std::flush;
}

long RejectLog::total() const {
  long n = 0;
  for (long c : counts_) n += c;
  return n;
}

}  // namespace cotrans
