#include "cotrans/sim/dds_team.hpp"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <iostream>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "cotrans/sim/plant_fallback.hpp"

namespace cotrans {

namespace {

using Clock = std::chrono::steady_clock;

double secondsSince(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

constexpr const char* kStateTopic = "cotrans/state";
constexpr const char* kPredictionTopic = "cotrans/prediction";
constexpr const char* kStatusTopic = "cotrans/status";
constexpr const char* kHelloTopic = "cotrans/hello";
constexpr const char* kGoalTopic = "cotrans/goal";  // any node may write it (ROS 2's default QoS)
// a peer that announced only another scenario for this long is refused for good [s]
constexpr double kMismatchGrace = 1.0;
constexpr double kPoll = 0.002;       // the longest a process sleeps in one wait [s]
constexpr double kStartupWait = 1.0;  // real time: the first predictions' extra wait [s]

DdsQos topicQos(const DdsTeamOptions& o) {
  DdsQos q;
  q.reliable = true;
  q.transient_local = true;
  q.depth = 32;
  q.deadline_s = o.deadline_s;
  q.lease_s = o.lease_s;
  return q;
}

// the announcements: written once, no deadline (the writer is silent afterwards)
DdsQos helloQos(const DdsTeamOptions& o) {
  DdsQos q = topicQos(o);
  q.deadline_s = 0.0;
  return q;
}

Hello helloOf(const Scenario& sc, int sender, std::uint64_t digest) {
  Hello h;
  h.sender = sender;
  h.scenario_digest = digest;
  h.scenario = sc.name();
  h.source = sc.source().empty() ? "built-in" : sc.source();
  return h;
}

std::string describe(const Hello& h) {
  return "scenario '" + h.scenario + "' from " + h.source + " (digest " +
         digestText(h.scenario_digest) + ")";
}

/// Bad input from a peer: the team runs on two scenarios (exit 2).
struct ScenarioMismatch : std::invalid_argument {
  using std::invalid_argument::invalid_argument;
};

// the announcements a process has seen: which peers run its scenario, which another one
struct HelloBook {
  Hello self;
  std::string who;
  int agents = 0;
  std::set<int> matching;
  std::map<int, std::pair<Hello, Clock::time_point>> other;  // sender -> first mismatch
  void add(std::vector<Hello>&& hellos, DdsReader<Hello>& reader) {
    for (Hello& h : hellos) {
      if (h.scenario_digest == self.scenario_digest) {
        matching.insert(h.sender);
        continue;
      }
      reader.reject({RejectReason::kScenarioDigest, "scenario_digest",
                     digestText(h.scenario_digest) + ", this process runs " +
                         digestText(self.scenario_digest)},
                    h.sender);
      if (!other.count(h.sender)) {
        const std::string line = who + ": refused " + senderName(h.sender, agents) + ": it runs " +
                                 describe(h) + ", " + who + " runs " + describe(self) + "\n";
        std::cerr << line << std::flush;
        other.emplace(h.sender, std::make_pair(std::move(h), Clock::now()));
      }
    }
  }
  // a peer that announced only another scenario, for longer than kMismatchGrace
  void refuseMismatch(int sender) const {
    if (matching.count(sender)) return;
    const auto it = other.find(sender);
    if (it == other.end() || secondsSince(it->second.second) < kMismatchGrace) return;
    throw ScenarioMismatch(who + ": " + senderName(sender, agents) + " runs " +
                           describe(it->second.first) + ", but " + who + " runs " + describe(self) +
                           ": every process of a team must load the same scenario (the same "
                           "file, --duration and --speed-margin)");
  }
};

long total(const RejectCounts& c) {
  long n = 0;
  for (long v : c) n += v;
  return n;
}

void add(RejectCounts& to, const RejectCounts& c) {
  for (std::size_t k = 0; k < to.size(); ++k) to[k] += c[k];
}

// at exit: "agent 2: dropped 12 samples as invalid (size 8, writer 4)"
void logRejected(const std::string& who, const RejectCounts& c) {
  if (total(c) == 0) return;
  std::string line = who + ": dropped " + std::to_string(total(c)) + " samples as invalid (";
  bool first = true;
  for (std::size_t k = 0; k < c.size(); ++k) {
    if (c[k] == 0) continue;
    line += (first ? "" : ", ") + std::string(toString(static_cast<RejectReason>(k))) + " " +
            std::to_string(c[k]);
    first = false;
  }
  std::cerr << line + ")\n" << std::flush;
}

std::runtime_error timeoutError(const std::string& who, const std::string& what, double s) {
  return std::runtime_error(who + ": no " + what + " within " + std::to_string(s) + " s");
}

// the newest prediction of each sender, duplicates and reordered (older) ones ignored
struct PredictionInbox {
  int self = -1;  // the receiving agent: its own predictions come back from DDS, unused
  std::map<int, Prediction> latest;
  int duplicates = 0, out_of_order = 0;
  void add(std::vector<Prediction>&& ps) {
    for (Prediction& p : ps) {
      if (p.sender == self) continue;
      const auto it = latest.find(p.sender);
      if (it != latest.end()) {
        if (p.sequence == it->second.sequence) {
          ++duplicates;
          continue;
        }
        // a restarted sender counts again from zero: its sample index is the newer one
        if (p.sequence < it->second.sequence && p.sample <= it->second.sample) {
          ++out_of_order;
          continue;
        }
      }
      latest[p.sender] = std::move(p);
    }
  }
  const Prediction* of(int l) const {
    const auto it = latest.find(l);
    return it == latest.end() ? nullptr : &it->second;
  }
};

// the status an agent sends for its step (`hold`: the team's hold): its SolveRecord
AgentStatus statusOf(const AgentStepResult& r, int id, int j, double t, bool hold = false) {
  AgentStatus s;
  s.sender = id;
  s.sample = j;
  s.stamp = t;
  s.u = r.u;
  writeRecord(solveRecord(r, hold), s);
  return s;
}

// the transport's counts an agent reports in a status (also in a late one, not applied)
void countStatus(const AgentStatus& s, TransportStats& ts) {
  ts.predictions_sent += s.sent;
  ts.dropped += s.dropped;
  ts.delayed += s.delayed;
  ts.duplicated += s.duplicated;
  ts.reordered += s.reordered;
  ts.duplicates_ignored += s.duplicates_ignored;
  ts.out_of_order_ignored += s.out_of_order_ignored;
  ts.stale_predictions += s.stale_predictions;
  ts.missing_predictions += s.missing_predictions;
}

// the plant's record of one agent's status: the record the agent made (AgentRunStats::append,
// as in process; a status carries no prefetch time), its hold and its transport counts
void recordStatus(const AgentStatus& s, AgentRunStats& st, TransportStats& ts) {
  const SolveRecord r = recordOf(s);  // validated on arrival (comm/validation.hpp)
  if (r.source == InputSource::kHold) ++ts.agent_holds;
  st.append(r);
  countStatus(s, ts);
}

}  // namespace

std::string digestText(std::uint64_t d) {
  char b[24];
  std::snprintf(b, sizeof b, "0x%016llx", static_cast<unsigned long long>(d));
  return b;
}

TeamShape teamShape(const Scenario& sc, std::uint64_t digest) {
  if (digest == 0)
    throw std::invalid_argument(
        "DdsTeamOptions::scenario_digest: not set (scenarioDigest(scenario), "
        "io/scenario_yaml.hpp)");
  TeamShape s;
  s.digest = digest;
  s.m = sc.team().m();
  for (int i = 0; i < sc.team().agents(); ++i) {
    s.nq.push_back(sc.team().robots[static_cast<std::size_t>(i)].nq());
    s.nodes.push_back(sc.settingsOf(i).horizon + 1);
  }
  return s;
}

void DdsTeamOptions::validate() const {
  if (dds.domain < 0 || dds.domain > 232)
    throw std::invalid_argument("--domain: 0..232 expected, got " + std::to_string(dds.domain));
  if (!(agent_deadline_s > 0))
    throw std::invalid_argument("--agent-deadline: positive seconds expected");
  if (max_prediction_age < 0)
    throw std::invalid_argument("--max-prediction-age: non-negative samples expected");
  if (!(timeout_s > 0) || !(input_timeout_s > 0) || !(lease_s > 0) || !(deadline_s > 0))
    throw std::invalid_argument("DDS timeouts, lease and deadline: positive seconds expected");
  faults.validate();
  if (lockstep && faults.drop > 0)
    throw std::invalid_argument(
        "--lockstep waits for every prediction: it cannot run with --drop (use the real-time "
        "mode)");
  if (!(pace >= 0.0 && pace <= 1e3))
    throw std::invalid_argument("--pace: a factor in (0, 1000] expected");
  if (!(carry_margin >= 0.0 && carry_margin < 1.0))
    throw std::invalid_argument("carry_margin: a value in [0, 1) expected");
  if (lockstep && pace > 0.0)
    throw std::invalid_argument(
        "--pace: the paced plant does not wait; --lockstep waits for "
        "every message (choose one)");
  if (lockstep && stall.any())
    throw std::invalid_argument(
        "--stall-agent: --lockstep waits for every input and prediction (use the real-time or "
        "the paced mode)");
  stall.validate(kMaxAgents);
  if (stall.any() && stall.factor > 1.0 && !(pace > 0.0))
    throw std::invalid_argument(
        "--stall-factor: slowed solves miss deadlines only in wall-clock time: it needs --pace");
}

std::atomic<bool>& ddsStopRequested() {
  static std::atomic<bool> stop{false};
  return stop;
}

namespace {

// one agent process on DDS (runDdsAgent): its links to the team, what it received, its failover
// bookkeeping, and the steps of one sampling instant
struct DdsAgentProcess {
  DdsAgentProcess(const Scenario& scenario, int agent_id, const DdsTeamOptions& options,
                  DecentralizedAgent& controller)
      : sc(scenario),
        id(agent_id),
        o(options),
        agent(controller),
        N(sc.team().agents()),
        m(sc.team().m()),
        // paced: agent i waits at most i levels (its priority) for the predictions, each a
        // share of the plant's deadline h / pace, so that the lowest-priority agent still has
        // time to solve
        level_wait(o.pace > 0.0 ? std::min(o.agent_deadline_s, sc.dt() / (o.pace * (N + 1)))
                                : o.agent_deadline_s),
        who("agent " + std::to_string(id + 1)),
        shape(teamShape(sc, o.scenario_digest)),
        participant(o.dds),
        qos(topicQos(o)),
        states(participant, kStateTopic, qos),
        predictions(participant, kPredictionTopic, qos),
        peers(participant, kStatusTopic, qos),
        hellos(participant, kHelloTopic, helloQos(o)),
        prediction_out(participant, kPredictionTopic, qos),
        status_out(participant, kStatusTopic, qos),
        hello_out(participant, kHelloTopic, helloQos(o)),
        book{helloOf(sc, id, shape.digest), who, N, {}, {}},
        outbox(o.faults, id) {
    states.validateWith(shape, who);
    predictions.validateWith(shape, who);
    peers.validateWith(shape, who);
    hellos.validateWith(shape, who);
    hello_out.write(book.self);
    t0 = Clock::now();
    inbox.self = id;
  }

  // what this agent dropped, reported to the plant in its statuses (the part not sent yet)
  std::vector<int> unreported() {
    RejectCounts c{};
    add(c, states.rejected());
    add(c, predictions.rejected());
    add(c, peers.rejected());
    add(c, hellos.rejected());
    std::vector<int> d(c.size());
    for (std::size_t k = 0; k < c.size(); ++k) d[k] = static_cast<int>(c[k] - reported[k]);
    reported = c;
    return d;
  }

  void flush() {
    outbox.flush(secondsSince(t0), [&](const Prediction& p) { prediction_out.write(p); });
  }

  // failover: the highest-epoch configuration seen in the other agents' samples
  void note(const ConfigurationTag& tag) {
    if (!o.failover) return;
    if (tag.epoch <= (newest ? newest->epoch : agent.configuration().epoch)) return;
    try {
      newest = configurationOf(tag, N);
    } catch (const std::invalid_argument&) {  // (validated on receipt)
    }
  }

  void takePredictions() {
    std::vector<Prediction> ps = predictions.take();
    for (const Prediction& p : ps)
      if (p.sender != id) note(p.configuration);
    inbox.add(std::move(ps));
  }

  void drainPeers() {
    for (AgentStatus& s : peers.take()) {
      if (s.sender == id) continue;
      note(s.configuration);
      auto it = peer_status.find(s.sender);
      if (it == peer_status.end() || s.sample >= it->second.sample) peer_status[s.sender] = s;
    }
  }

  // the newest measured state; false: a stop was requested
  bool waitForState(std::optional<MeasuredState>& state) {
    const auto wait0 = Clock::now();
    while (!state) {
      if (ddsStopRequested()) return false;
      // a plant on another scenario: refused (its states are dropped on their digest)
      book.add(hellos.take(), hellos);
      book.refuseMismatch(-1);
      for (MeasuredState& s : states.take())
        if (s.sample > last_sample || s.done) state = std::move(s);
      if (state) break;
      flush();
      takePredictions();
      drainPeers();
      if (secondsSince(wait0) > o.timeout_s) throw timeoutError(who, "measured state", o.timeout_s);
      states.waitForData(kPoll);
    }
    return true;
  }

  // the plant is done: leave the last predictions in the transport before exiting
  void finish() {
    outbox.flush(1e300, [&](const Prediction& p) { prediction_out.write(p); });
    unreported();
    logRejected(who, reported);
  }

  // a process that joins a running team (a restart) learns the configuration first: the other
  // agents' newest prediction and status (transient local) carry it; false: a stop was requested
  bool learnTheConfiguration() {
    const auto join0 = Clock::now();
    while (peer_status.empty() && inbox.latest.empty()) {
      if (ddsStopRequested()) return false;
      if (secondsSince(join0) > o.timeout_s)
        throw timeoutError(who, "sample of another agent to join the team by", o.timeout_s);
      takePredictions();
      drainPeers();
      peers.waitForData(kPoll);
    }
    drainPeers();
    takePredictions();
    return true;
  }

  // the input this instant starts from, and the instants this agent did not solve
  void catchUp(const MeasuredState& state, int j) {
    const bool has_u = state.u.size() == static_cast<Eigen::Index>(N) * m;
    if (has_u && agent.isLeader()) {
      // the inputs the team applied: the leader's wrench-rate rows of its followers start there
      team_u.resize(static_cast<std::size_t>(N));  // inline storage: no allocation after the first
      for (int l = 0; l < N; ++l)
        team_u[static_cast<std::size_t>(l)] = state.u.segment(static_cast<Eigen::Index>(l) * m, m);
      agent.setTeamInputs(team_u);
    }
    if (!joined) {  // a (re)started process starts from the inputs applied so far
      if (has_u) agent.setInput(state.u.segment(static_cast<Eigen::Index>(id) * m, m));
      joined = true;
    } else if (has_u) {
      // the plant applied another input than this agent's last one (its input was late: the
      // plan keeper or the brake stood in): the input-rate bound starts from what was applied
      const VecT<double> applied = state.u.segment(static_cast<Eigen::Index>(id) * m, m);
      if (last_sent && applied != *last_sent) agent.setInput(applied);
    }
    // instants this agent did not solve (a stall, or states it fell behind on): its plan aged
    if (last_solved >= 0 && j - last_solved > 1) agent.elapse(j - last_solved - 1);
    last_solved = j;
  }

  // the object goal in effect from this instant (the plant's, MeasuredState::x_des): every agent
  // steers to it, in whatever role it has now or takes later
  void followGoal(const MeasuredState& state, double t) {
    if (state.x_des.size() != m) return;
    if (state.goal_id != goal_id || agent.goal() != state.x_des) {
      agent.setGoal(state.x_des);
      if (goal_id != state.goal_id)
        std::cerr << who << ": t = " << t << " s: goal " << state.goal_id << "\n" << std::flush;
      goal_id = state.goal_id;
    }
  }

  // failover: the configuration of this instant. The highest epoch seen, and without every
  // live agent noticed dead at an earlier instant (the next by priority leads if it led); an
  // agent that is not live in it rejoins as the lowest-priority follower
  void adopt(const MeasuredState& state, int j, double t) {
    if (!o.failover) return;
    TeamConfiguration cfg = agent.configuration();
    bool changed = false;
    if (newest && newest->epoch > cfg.epoch) {
      cfg = *newest;
      changed = true;
    }
    newest.reset();
    if (!cfg.isLive(id)) {
      // a restarted process (or one the others took for dead): from what its drives applied
      cfg = cfg.rejoined(id);
      RobotData d(sc.team().robots[static_cast<std::size_t>(id)]);
      agent.setInput(passiveWrench(sc, d, id, state.x));
      changed = true;
    }
    if (!safe_stop)
      for (const int l : std::vector<int>(cfg.live)) {
        const auto it = dead_since.find(l);
        if (l == id || it == dead_since.end() || it->second >= j) continue;
        const TeamConfiguration next = cfg.without(l);
        std::string why;
        if (!canCarry(agent.task(), next, state.x, o.carry_margin, &why)) {
          safe_stop = true;
          std::cerr << who << ": t = " << t << " s: safe stop: the live agents cannot carry agent "
                    << l + 1 << "'s robot: " << why << "\n"
                    << std::flush;
          break;
        }
        cfg = next;
        changed = true;
      }
    for (auto it = dead_since.begin(); it != dead_since.end();)
      it = cfg.isLive(it->first) ? std::next(it) : dead_since.erase(it);
    if (!changed) return;
    agent.reconfigure(cfg, makeSolver(o.solver, sc.solver()), state.x);
    std::cerr << who << ": t = " << t << " s: team configuration " << cfg.describe() << "\n"
              << std::flush;
  }

  // failover: a live agent whose prediction writer lost its liveliness is dead. Not one whose
  // predictions are merely old: unpaced, simulated time runs as fast as the agents answer, and
  // a few instants of silence are a few ms of delivery jitter or a run of dropped samples (with
  // that rule, --drop 0.5 made 12 false failovers in 20 s and broke the arm-speed bound; a
  // lagging transport once made a live follower "dead" in the middle of the obstacle passage).
  // A live but silent agent holds the team by the fallback rules until it answers again.
  void noticeDeaths(int j) {
    if (!o.failover) return;
    const TeamConfiguration& cfg = agent.configuration();
    const std::set<int> gone = predictions.notAliveSenders();
    for (const int l : cfg.live) {
      if (l == id || dead_since.count(l)) continue;
      const bool dead = gone.count(l) > 0;
      if (dead) dead_since[l] = j;
    }
  }

  // lock-step: the plant waits for every live agent's input until its liveliness is lost, so a
  // robot without its agent's input over the last interval (the state's `applied`) had a dead
  // agent then: noticed at that instant by every agent alike (a low-priority follower's death
  // too, whose predictions nobody waits for)
  void noticeLockstepDeaths(const MeasuredState& state, int j) {
    if (o.failover && o.lockstep && state.applied.size() == static_cast<std::size_t>(N))
      for (const int l : agent.configuration().live) {
        const int a = state.applied[static_cast<std::size_t>(l)];
        if (l != id && a >= 1 && a <= 3 && !dead_since.count(l)) dead_since[l] = j - 1;
      }
  }

  // the agents of higher priority in this agent's configuration
  std::vector<int> higher() const {
    std::vector<int> h;
    for (const int l : agent.configuration().live) {
      if (l == id) break;
      h.push_back(l);
    }
    return h;
  }

  // the higher-priority agents' predictions of instant j are all here
  bool haveAll(int j) const {
    for (const int l : higher()) {
      const Prediction* p = inbox.of(l);
      if (!p || p->sample < j) {
        if (dead_since.count(l)) continue;  // failover: dead, not waited for
        return false;
      }
    }
    return true;
  }

  // waits for the higher-priority agents' predictions of instant j, in priority order, until
  // its share of the deadline (lock-step: until they are all here); false: a stop was requested
  bool waitForPredictions(const MeasuredState& state, int j, double t, Clock::time_point recv0) {
    for (int round = 0;; ++round) {
      for (;;) {
        takePredictions();
        flush();
        noticeDeaths(j);
        if (haveAll(j)) break;
        if (ddsStopRequested()) return false;
        const double waited = secondsSince(recv0);
        // until the first prediction of every higher-priority agent arrived (the team starts up,
        // the first solves take longest) the agent waits kStartupWait longer: there is no plan to
        // fall back on yet
        bool starting = false;
        for (const int l : higher()) starting = starting || inbox.of(l) == nullptr;
        if (o.lockstep) {
          if (waited > o.timeout_s)
            throw timeoutError(who, "prediction of instant " + std::to_string(j), o.timeout_s);
        } else if (waited >= agent.configuration().priorityOf(id) * level_wait +
                                 (starting ? kStartupWait : 0.0)) {
          break;
        }
        predictions.waitForData(kPoll);
      }
      drainPeers();
      // a higher epoch arrived with this instant's predictions (the new leader's first plan)
      if (!(o.failover && newest && newest->epoch > agent.configuration().epoch) || round >= 2)
        break;
      adopt(state, j, t);
    }
    return true;
  }

  // whether this agent holds the team at instant j, and why
  struct Hold {
    int stale = 0, missing = 0;  // the higher-priority agents' predictions
    bool own = false;            // this agent holds the team
    bool follow = false;         // a peer holds
  };
  Hold holdOf(const MeasuredState& state, int j) {
    Hold h;
    for (const int l : higher()) {
      const Prediction* p = inbox.of(l);
      if (!p || j - p->sample > o.max_prediction_age)
        ++h.missing;
      else if (p->sample < j)
        ++h.stale;
    }
    // a peer whose writer lost its liveliness (a dead process) holds the team, and so does a
    // peer that holds for its own reasons at this or the previous instant
    std::set<int> dead = peers.notAliveSenders();
    if (o.failover)  // a passive robot's dead agent holds nobody
      for (auto it = dead.begin(); it != dead.end();)
        it = agent.configuration().isLive(*it) ? std::next(it) : dead.erase(it);
    for (const auto& [l, s] : peer_status)
      if (s.holding && s.sample >= j - 1) h.follow = true;
    // a robot the plant stopped or braked over the last interval (its agent is silent, stalled
    // or dead, its plan ran out) holds the team, as in process
    bool stopped_peer = false;
    if (state.applied.size() == static_cast<std::size_t>(N))
      for (int l = 0; l < N; ++l)
        if (l != id && (state.applied[static_cast<std::size_t>(l)] == 2 ||
                        state.applied[static_cast<std::size_t>(l)] == 3))
          stopped_peer = true;
    // the safe stop (failover: the live agents cannot carry the dead agent's robot) holds to the
    // end, in every mode
    h.own = safe_stop || (!o.lockstep && (h.missing > 0 || !dead.empty() || stopped_peer));
    return h;
  }

  // this agent's solve of instant j (held, or on the leader's plan) as the status it sends
  AgentStatus solve(const MeasuredState& state, int j, double t, const Hold& hold) {
    AgentStatus status;
    const auto fresh = [&](int l) -> const Prediction* {
      const Prediction* p = inbox.of(l);
      return p && j - p->sample <= o.max_prediction_age ? p : nullptr;
    };
    if (hold.own || (!o.lockstep && hold.follow)) {
      // the team holds: every agent steers the object to rest at the pose they all measure,
      // with every constraint of its FHOCP (the stale or missing plan is not used)
      const VecT<double> pose = agent.objectPose(state.x);
      const AgentStepResult r = agent.step(j, t, state.x, fresh, nullptr, &pose);
      status = statusOf(r, id, j, t, /*hold=*/true);
      status.holding = hold.own;
    } else {
      const AgentStepResult r =
          agent.step(j, t, state.x, fresh, inbox.of(agent.configuration().leader()));
      status = statusOf(r, id, j, t);
    }
    // the input the agent applies (with offset-free control, less its disturbance estimate: the
    // solver's r.u is the model input), as the in-process loop applies it
    status.u = agent.u();
    status.stale_predictions = hold.stale;
    status.missing_predictions = hold.missing;
    status.u_plan = agent.plannedInputs();
    return status;
  }

  // the slowed stall (factor > 1): the solve takes `factor` times its wall time, and ends
  // with the stall at the latest (paced: its end is (T + D - t) / pace after this state)
  void slowDown(double t, Clock::time_point solve0, Clock::time_point state_wall) const {
    const double slow = (o.stall.factor - 1.0) * secondsSince(solve0);
    const double left = (o.stall.at_s + o.stall.for_s - t) / o.pace;
    const auto until = std::min(Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                                   std::chrono::duration<double>(slow)),
                                state_wall + std::chrono::duration_cast<Clock::duration>(
                                                 std::chrono::duration<double>(left)));
    while (Clock::now() < until && !ddsStopRequested())
      std::this_thread::sleep_for(std::chrono::microseconds(500));
  }

  // sends this instant's prediction, then the status with the transport's counts
  void publish(AgentStatus& status, int j, double t) {
    Prediction plan = agent.prediction(j, t);
    plan.scenario_digest = shape.digest;
    plan.configuration = tagOf(agent.configuration());
    outbox.send(plan, secondsSince(t0));
    flush();
    const FaultCounts fc = outbox.takeCounts();
    status.sent = fc.sent;
    status.dropped = fc.dropped;
    status.delayed = fc.delayed;
    status.duplicated = fc.duplicated;
    status.reordered = fc.reordered;
    status.duplicates_ignored = inbox.duplicates - seen_duplicates;
    status.out_of_order_ignored = inbox.out_of_order - seen_out_of_order;
    seen_duplicates = inbox.duplicates;
    seen_out_of_order = inbox.out_of_order;
    status.rejected = unreported();
    status.scenario_digest = shape.digest;
    status.configuration = tagOf(agent.configuration());
    status_out.write(status);
    last_sent = status.u;
  }

  const Scenario& sc;
  const int id;
  const DdsTeamOptions& o;
  DecentralizedAgent& agent;
  std::vector<VecT<double>> team_u;  ///< catchUp: every agent's applied input, for the leader
  const int N;
  const int m;
  const double level_wait;
  const std::string who;
  const TeamShape shape;
  DdsParticipant participant;
  const DdsQos qos;
  DdsReader<MeasuredState> states;
  DdsReader<Prediction> predictions;
  DdsReader<AgentStatus> peers;
  DdsReader<Hello> hellos;
  DdsWriter<Prediction> prediction_out;
  DdsWriter<AgentStatus> status_out;
  DdsWriter<Hello> hello_out;
  HelloBook book;
  RejectCounts reported{};
  FaultyOutbox<Prediction> outbox;
  Clock::time_point t0;  // the process's start: the outbox's clock
  PredictionInbox inbox;
  std::map<int, AgentStatus> peer_status;  // the newest status of every other agent
  // failover (docs/transport.md, "Failover"): the highest-epoch configuration seen in the other
  // agents' samples, the instant each live agent was first noticed dead, and the safe stop
  std::optional<TeamConfiguration> newest;
  std::map<int, int> dead_since;
  bool safe_stop = false;
  int last_sample = -1;
  int last_solved = -1;                   // the last instant this agent solved (a stall skips some)
  std::optional<VecT<double>> last_sent;  // the input of this agent's last status
  bool joined = false;
  int seen_duplicates = 0, seen_out_of_order = 0;
  std::int64_t goal_id = 0;  // the goal this agent steers to (0: the scenario's)
};

}  // namespace

int runDdsAgent(const Scenario& sc, int id, const DdsTeamOptions& o) {
  o.validate();
  const int N = sc.team().agents();
  o.stall.validate(N);
  DecentralizedAgent agent(sc.teamTask(), id, makeSolver(o.solver, sc.solver()));
  DdsAgentProcess p(sc, id, o, agent);
  for (;;) {
    std::optional<MeasuredState> state;
    if (!p.waitForState(state)) return 1;
    const auto state_wall = Clock::now();  // (the plant's clock, paced: t = state->stamp)
    if (state->done) {
      p.finish();
      return 0;
    }
    const int j = state->sample;
    const double t = state->stamp;
    p.last_sample = j;
    if (o.on_state) o.on_state(t);
    // a restarted process joins at its time (simulated): silent before, it only listens
    if (!p.joined && o.join_at_s >= 0.0 && t < o.join_at_s - 1e-9) continue;
    // the stall fault: this instant's computation does not happen in time, nothing is sent
    if (o.stall.covers(id, t) && o.stall.factor == 1.0) continue;
    if (!p.joined && o.failover && j > 0 && !p.learnTheConfiguration()) return 1;
    p.catchUp(*state, j);
    p.followGoal(*state, t);
    const auto recv0 = Clock::now();
    p.drainPeers();
    p.noticeLockstepDeaths(*state, j);
    p.adopt(*state, j, t);
    if (!p.waitForPredictions(*state, j, t, recv0)) return 1;
    const DdsAgentProcess::Hold hold = p.holdOf(*state, j);
    const auto solve0 = Clock::now();
    AgentStatus status = p.solve(*state, j, t, hold);
    if (o.stall.covers(id, t)) p.slowDown(t, solve0, state_wall);
    p.publish(status, j, t);
  }
}

namespace {

// The plant process's side of a DDS team as the ClosedLoop's controller: at each sampling
// instant it publishes the measured state, collects the agents' inputs (lock-step, paced or
// real-time), applies the plant's fallbacks for the missing ones and follows the team's
// configuration (failover). Constructed, it has met every agent on this scenario.
class DdsPlantSide final : public TeamController {
 public:
  DdsPlantSide(const Scenario& sc, const DdsTeamOptions& o);
  RunResult initialResult() const override;
  void computeInputs(int j, double t, const Eigen::VectorXd& x, std::vector<VecT<double>>& u,
                     RunResult& res) override;
  const std::vector<char>* passive() const override { return &passive_; }
  const VecT<double>* goal() const override { return &goal_; }
  /// After the run: the agents told to exit, the last reports read, the drops counted.
  void finish(RunResult& r);

 private:
  static std::string processKey(int i) { return "agent_" + std::to_string(i + 1); }
  void waitForTheTeam();
  // what an agent reports it dropped
  void tally(const AgentStatus& a, TransportStats& ts);
  // a configuration newer than the plant's (failover): its passive robots from this instant
  void adoptTag(const ConfigurationTag& tag, double t, RunResult& res);
  void publishState(int j, double t, const Eigen::VectorXd& x, const std::vector<VecT<double>>& u);
  // the goals that arrived: each checked (checkGoal), the last valid one in effect from now on
  void takeGoals(double t, RunResult& res);
  // the inputs of instant j that arrived by its deadline, by sender
  std::map<int, AgentStatus> collectInputs(int j, double t, RunResult& res);
  // a death the rest cannot carry: the safe stop
  void checkCarry(int j, double t, const Eigen::VectorXd& x, const std::map<int, AgentStatus>& got,
                  RunResult& res);
  // the received inputs, the passive robots' torques and the fallbacks of the missing ones
  void applyInputs(int j, double t, const Eigen::VectorXd& x, const std::map<int, AgentStatus>& got,
                   std::vector<VecT<double>>& u, RunResult& res);

  const Scenario& sc_;
  const DdsTeamOptions& o_;
  const int N_, m_;
  const bool paced_;
  // what the agents know of the task, made once (canCarry reads it in the loop)
  const std::shared_ptr<const TeamTask> task_;
  const TeamShape shape_;
  DdsParticipant participant_;
  const DdsQos qos_;
  DdsWriter<MeasuredState> state_out_;
  DdsReader<AgentStatus> statuses_;
  DdsWriter<Hello> hello_out_;
  DdsReader<Hello> hellos_;
  DdsReader<Goal> goals_;
  HelloBook book_;
  VecT<double> goal_;         // the object goal in effect (the scenario's until one is applied)
  std::int64_t goal_id_ = 0;  // its Goal's id (0: the scenario's)
  // what the plant applies for an instant without an input from an agent: its kept plan, then
  // the robot's own brake
  std::vector<PlantFallback> plant_side_;
  BrakeCheck brake_check_;  // whether the kept plans can be braked from (applyPlantFallbacks)
  std::set<int> lost_;      // agents without an input at the last instant
  // paced: the instant of each agent's newest input (applied or late): a sign of life
  std::vector<int> heard_;
  // whose input each robot had over the last interval (MeasuredState::applied)
  std::vector<int> applied_;
  bool stopped_ = false;
  // failover (docs/transport.md, "Failover"): the plant's configuration, the highest epoch any
  // status carried; the passive robots it makes (at the sampling instant the epoch arrives)
  TeamConfiguration pcfg_;
  std::vector<char> passive_;
  std::vector<RobotData> pdata_;
  std::map<int, int> noticed_;  // live agents without input and not alive: since which instant
  bool rejoin_waited_ = false;  // lock-step: the instant of --rejoin-at came
  Clock::time_point pace0_{};   // paced: the wall-clock deadline of instant 0
  Clock::duration period_{};
};

DdsPlantSide::DdsPlantSide(const Scenario& sc, const DdsTeamOptions& o)
    : sc_(sc),
      o_(o),
      N_(sc.team().agents()),
      m_(sc.team().m()),
      paced_(o.pace > 0.0),
      task_(sc.teamTask()),
      shape_(teamShape(sc, o.scenario_digest)),
      participant_(o.dds),
      qos_(topicQos(o)),
      state_out_(participant_, kStateTopic, qos_),
      statuses_(participant_, kStatusTopic, qos_),
      hello_out_(participant_, kHelloTopic, helloQos(o)),
      hellos_(participant_, kHelloTopic, helloQos(o)),
      goals_(participant_, kGoalTopic, ros2DefaultQos()),
      book_{helloOf(sc, -1, shape_.digest), "plant", N_, {}, {}},
      goal_(sc.x_des()),
      brake_check_(sc),
      heard_(static_cast<std::size_t>(N_), -1),
      applied_(static_cast<std::size_t>(N_), 0),
      pcfg_(TeamConfiguration::initial(N_)),
      passive_(static_cast<std::size_t>(N_), 0),
      period_(std::chrono::duration_cast<Clock::duration>(
          std::chrono::duration<double>(paced_ ? sc.dt() / o.pace : 0.0))) {
  statuses_.validateWith(shape_, "plant");
  hellos_.validateWith(shape_, "plant");
  goals_.validateWith(shape_, "plant");
  for (int i = 0; i < N_; ++i) plant_side_.emplace_back(sc, i);
  for (const RobotModel& r : sc.team().robots) pdata_.emplace_back(r);
  hello_out_.write(book_.self);
  waitForTheTeam();
}

// every agent is there, on this scenario, before the first instant
void DdsPlantSide::waitForTheTeam() {
  const auto start = Clock::now();
  auto announced = [&] {
    for (int i = 0; i < N_; ++i)
      if (!book_.matching.count(i)) return false;
    return true;
  };
  for (;;) {
    book_.add(hellos_.take(), hellos_);
    for (int i = 0; i < N_; ++i) book_.refuseMismatch(i);
    if (state_out_.matchedReaders() >= N_ && statuses_.matchedWriters() >= N_ && announced()) break;
    if (ddsStopRequested()) throw std::runtime_error("plant: stopped before the agents joined");
    if (secondsSince(start) > o_.timeout_s) {
      std::string silent;
      for (int i = 0; i < N_; ++i)
        if (!book_.matching.count(i)) silent.append(" ").append(std::to_string(i + 1));
      throw std::runtime_error(
          "plant: " + std::to_string(statuses_.matchedWriters()) + " of " + std::to_string(N_) +
          " agents joined within " + std::to_string(o_.timeout_s) + " s" +
          (silent.empty() ? "" : "; not announced on this scenario:" + silent));
    }
    hellos_.waitForData(0.01);
  }
}

RunResult DdsPlantSide::initialResult() const {
  RunResult init;
  init.controller = "decentralized";
  init.solver = o_.solver;
  init.agents.resize(static_cast<std::size_t>(N_));
  for (int i = 0; i < N_; ++i)
    init.agents[static_cast<std::size_t>(i)].role = i == 0 ? "leader" : "follower";
  init.transport.transport = "dds";
  init.transport.mode = o_.lockstep ? "lockstep" : paced_ ? "paced" : "real-time";
  init.transport.pace = o_.pace;
  init.transport.stall = o_.stall;
  init.transport.domain = o_.dds.domain;
  init.transport.scenario_digest = shape_.digest;
  // summary.json's keys: "plant", "agent_1", ...
  init.transport.rejected_by["plant"] = 0;
  for (int i = 0; i < N_; ++i) init.transport.rejected_by[processKey(i)] = 0;
  return init;
}

void DdsPlantSide::tally(const AgentStatus& a, TransportStats& ts) {
  long n = 0;
  for (std::size_t k = 0; k < a.rejected.size() && k < ts.rejected.size(); ++k) {
    ts.rejected[k] += a.rejected[k];
    n += a.rejected[k];
  }
  ts.rejected_by[processKey(a.sender)] += n;
}

void DdsPlantSide::adoptTag(const ConfigurationTag& tag, double t, RunResult& res) {
  if (!o_.failover || tag.epoch <= pcfg_.epoch) return;
  TeamConfiguration next;
  try {
    next = configurationOf(tag, N_);
  } catch (const std::invalid_argument&) {
    return;  // (validated on receipt)
  }
  TransportStats& ts = res.transport;
  bool dropped = false, rejoined = false;
  for (int i = 0; i < N_; ++i) {
    dropped = dropped || (next.isPassive(i) && !pcfg_.isPassive(i));
    rejoined = rejoined || (!next.isPassive(i) && pcfg_.isPassive(i));
  }
  if (dropped) {
    ++ts.failovers;
    ts.failover_times_s.push_back(t);
  }
  if (rejoined) {
    ++ts.rejoins;
    ts.rejoin_times_s.push_back(t);
  }
  pcfg_ = std::move(next);
  for (int i = 0; i < N_; ++i) passive_[static_cast<std::size_t>(i)] = pcfg_.isPassive(i) ? 1 : 0;
  for (auto it = noticed_.begin(); it != noticed_.end();)
    it = pcfg_.isLive(it->first) ? std::next(it) : noticed_.erase(it);
  ts.epoch = pcfg_.epoch;
  ts.configurations.emplace_back(t, pcfg_.describe());
  std::cerr << "plant: t = " << t << " s: team configuration " << pcfg_.describe() << "\n"
            << std::flush;
}

void DdsPlantSide::publishState(int j, double t, const Eigen::VectorXd& x,
                                const std::vector<VecT<double>>& u) {
  MeasuredState s;
  s.sample = j;
  s.stamp = t;
  s.x = x;
  s.scenario_digest = shape_.digest;
  s.u.resize(static_cast<Eigen::Index>(N_) * m_);
  for (int i = 0; i < N_; ++i)
    s.u.segment(static_cast<Eigen::Index>(i) * m_, m_) = u[static_cast<std::size_t>(i)];
  s.applied = applied_;
  s.x_des = goal_;
  s.goal_id = goal_id_;
  state_out_.write(s);
}

void DdsPlantSide::takeGoals(double t, RunResult& res) {
  TransportStats& ts = res.transport;
  for (Goal& g : goals_.take()) {
    ++ts.goals_received;
    if (const std::optional<GoalRefusal> r = checkGoal(sc_.problem(), g.x_des)) {
      ++ts.goals_rejected[toString(r->fault)];
      std::cerr << "plant: t = " << t << " s: goal " << g.id << " refused (" << toString(r->fault)
                << "): " << r->detail << "\n"
                << std::flush;
      continue;
    }
    goal_ = Eigen::Map<const Eigen::VectorXd>(g.x_des.data(),
                                              static_cast<Eigen::Index>(g.x_des.size()));
    goal_id_ = g.id;
    ++ts.goals_applied;
    ts.goal_time_s = t;
    const Eigen::IOFormat list(Eigen::StreamPrecision, Eigen::DontAlignCols, ", ", ", ");
    std::cerr << "plant: t = " << t << " s: goal " << g.id << " in effect: x_des = ["
              << goal_.transpose().format(list) << "]\n"
              << std::flush;
  }
  ts.goal_id = goal_id_;
  ts.goal.assign(goal_.data(), goal_.data() + goal_.size());
}

std::map<int, AgentStatus> DdsPlantSide::collectInputs(int j, double t, RunResult& res) {
  std::map<int, AgentStatus> got;
  // lock-step: at the first instant of --rejoin-at the passive agents' inputs are waited for
  const bool rejoin_now =
      o_.lockstep && o_.rejoin_at_s >= 0.0 && !rejoin_waited_ && t >= o_.rejoin_at_s - 1e-9;
  if (rejoin_now) rejoin_waited_ = true;
  const auto t0 = Clock::now();
  if (paced_ && j > 0 && t0 - (pace0_ + (j - 1) * period_) > period_ / 2) {
    // the plant itself overran its period (its integration, measurements and stops did not
    // fit): the schedule slips, so that the agents still get the period to answer in
    ++res.transport.plant_overruns;
    pace0_ += t0 - (pace0_ + (j - 1) * period_);
  }
  const Clock::time_point deadline = pace0_ + j * period_;  // paced, j > 0
  for (;;) {
    for (AgentStatus& a : statuses_.take()) {
      tally(a, res.transport);
      const auto ua = static_cast<std::size_t>(a.sender);
      heard_[ua] = std::max(heard_[ua], a.sample);
      adoptTag(a.configuration, t, res);
      if (a.sample == j) {
        got[a.sender] = std::move(a);
      } else if (a.sample < j) {
        // after its deadline: not applied, but its plan is newer than the kept one
        ++res.transport.late_inputs;
        countStatus(a, res.transport);
        plant_side_[ua].keep(a.sample, std::move(a.u_plan));
      }
    }
    if (static_cast<int>(got.size()) == N_) break;
    if (ddsStopRequested()) {
      stopped_ = true;
      break;
    }
    const double waited = secondsSince(t0);
    if (o_.failover && (o_.lockstep || j == 0)) {
      // failover: every live agent of the plant's configuration, or its death (liveliness);
      // a passive one only when it rejoins (lock-step, at --rejoin-at)
      const std::set<int> dead = statuses_.notAliveSenders();
      bool all = true;
      for (int i = 0; i < N_; ++i)
        if (!got.count(i) && (pcfg_.isPassive(i) ? rejoin_now : !dead.count(i))) all = false;
      if (all) break;
    }
    if (o_.lockstep || j == 0) {  // the first instant: the agents' first solves take longer
      if (waited > o_.timeout_s) {
        stopped_ = true;  // lock-step cannot go on without an agent
        break;
      }
    } else if (paced_) {
      if (Clock::now() >= deadline) break;  // what arrived by the deadline
    } else {
      // wait for the live agents only: a dead one is known through its lost liveliness, and a
      // stalled one sends nothing in the stall (its input is late by more than the period)
      const std::set<int> dead = statuses_.notAliveSenders();
      bool all_live = true;
      for (int i = 0; i < N_; ++i)
        if (!got.count(i) && !dead.count(i) && !o_.stall.covers(i, t) && !pcfg_.isPassive(i))
          all_live = false;
      if (all_live || waited > o_.input_timeout_s) break;
    }
    if (paced_ && j > 0)
      statuses_.waitForData(
          std::clamp(std::chrono::duration<double>(deadline - Clock::now()).count(), 0.0, kPoll));
    else
      statuses_.waitForData(kPoll);
  }
  if (paced_) {
    if (j == 0) pace0_ = Clock::now();
    // simulated time does not run ahead of the pace: the instant lasts until its deadline
    std::this_thread::sleep_until(j == 0 ? pace0_ : deadline);
  }
  return got;
}

void DdsPlantSide::checkCarry(int j, double t, const Eigen::VectorXd& x,
                              const std::map<int, AgentStatus>& got, RunResult& res) {
  if (!o_.failover || res.transport.safe_stop) return;
  // a death the agents fail over from at the next instant: when the rest cannot carry the
  // dead agent's robot (canCarry, the same test every agent makes on the same state), the
  // team comes to a safe stop instead
  const std::set<int> dead = statuses_.notAliveSenders();
  for (const int i : pcfg_.live)
    if (!got.count(i) && dead.count(i) && !noticed_.count(i)) noticed_[i] = j;
  for (const auto& [i, since] : noticed_) {
    std::string why;
    if (since < j && !canCarry(*task_, pcfg_.without(i), x, o_.carry_margin, &why)) {
      res.transport.safe_stop = true;
      res.transport.safe_stop_time_s = t;
      res.transport.safe_stop_reason = why;
      std::cerr << "plant: t = " << t << " s: safe stop: the live agents cannot carry agent "
                << i + 1 << "'s robot: " << why << "\n"
                << std::flush;
      break;
    }
  }
}

void DdsPlantSide::applyInputs(int j, double t, const Eigen::VectorXd& x,
                               const std::map<int, AgentStatus>& got, std::vector<VecT<double>>& u,
                               RunResult& res) {
  bool hold = false;
  lost_.clear();
  // no input from agent i by the deadline: its kept plan, then its robot's own stop, decided
  // for the team (applyPlantFallbacks); a passive robot has no agent and is not missing
  std::vector<char> missing(static_cast<std::size_t>(N_), 0);
  for (int i = 0; i < N_; ++i)
    missing[static_cast<std::size_t>(i)] = got.count(i) || pcfg_.isPassive(i) ? 0 : 1;
  // the plans that arrived in time are part of the team's motion that brake_check predicts
  for (const auto& [i, a] : got) plant_side_[static_cast<std::size_t>(i)].keep(j, a.u_plan);
  std::vector<PlantFallback::Kind> kinds(static_cast<std::size_t>(N_),
                                         PlantFallback::Kind::kPlanKeeper);
  if (applyPlantFallbacks(j, x, missing, plant_side_, u, kinds, &brake_check_, passive_))
    ++res.transport.kept_plans_refused;
  for (int i = 0; i < N_; ++i) {
    const auto ui = static_cast<std::size_t>(i);
    if (pcfg_.isPassive(i)) {
      // a dead agent's robot, carried by the live agents: its drives' torque (logged as its
      // wrench equivalent)
      u[ui] = passiveWrench(sc_, pdata_[ui], i, x);
      applied_[ui] = 4;
      ++res.transport.passive_instants;
      res.agents[ui].append(plantRecord(InputSource::kPassive));
      continue;
    }
    const auto it = got.find(i);
    if (it != got.end()) {
      recordStatus(it->second, res.agents[ui], res.transport);
      u[ui] = it->second.u;
      applied_[ui] = 0;
      // (its plan is kept: above, before the fallbacks)
      hold = hold || res.agents[ui].source.back() == InputSource::kHold;
      continue;
    }
    ++res.transport.input_deadlines_missed;
    if (o_.stall.covers(i, t)) ++res.transport.stalled_instants;
    // paced, a missed deadline is not a lost agent unless it stays silent for a horizon
    if (!paced_ || j - heard_[ui] > sc_.settingsOf(i).horizon) lost_.insert(i);
    hold = true;
    const PlantFallback::Kind k = kinds[ui];
    res.agents[ui].append(plantRecord(inputSourceOf(k)));
    countPlantInput(k, res.transport);
    applied_[ui] = k == PlantFallback::Kind::kPlanKeeper ? 1
                   : k == PlantFallback::Kind::kStop     ? 2
                                                         : 3;
  }
  if (hold) ++res.transport.team_hold_samples;
}

void DdsPlantSide::computeInputs(int j, double t, const Eigen::VectorXd& x,
                                 std::vector<VecT<double>>& u, RunResult& res) {
  takeGoals(t, res);
  publishState(j, t, x, u);
  book_.add(hellos_.take(), hellos_);  // late announcements of another scenario: counted
  if (o_.failover && j == 0) res.transport.configurations.emplace_back(0.0, pcfg_.describe());
  const std::map<int, AgentStatus> got = collectInputs(j, t, res);
  checkCarry(j, t, x, got, res);
  applyInputs(j, t, x, got, u, res);
  if (stopped_ && !res.plant_failed) {
    res.plant_failed = true;
    res.plant_error = ddsStopRequested() ? "stopped (signal)"
                                         : "lock-step: no input of instant " + std::to_string(j) +
                                               " within " + std::to_string(o_.timeout_s) + " s";
  }
}

void DdsPlantSide::finish(RunResult& r) {
  r.transport.liveliness_lost = statuses_.livelinessLost();
  r.transport.deadlines_missed = statuses_.deadlinesMissed();
  for (int i : lost_) r.transport.lost_agents.push_back(i + 1);
  // the run is over: the agents exit, then the plant (its writer keeps the message until read)
  MeasuredState done;
  done.sample = r.steps;
  done.stamp = r.sim_time_s;
  done.done = true;
  done.scenario_digest = shape_.digest;
  state_out_.write(done);
  const auto end0 = Clock::now();
  // (a dead agent's writer stays matched until its participant's lease ends: not waited for)
  while (statuses_.matchedWriters() > static_cast<int>(statuses_.notAliveSenders().size()) &&
         secondsSince(end0) < 5.0) {
    statuses_.waitForData(0.01);
    for (const AgentStatus& a : statuses_.take()) tally(a, r.transport);
  }
  book_.add(hellos_.take(), hellos_);
  // what the plant itself dropped; a goal that did not pass the wire's checks is a refused goal
  // (goals that arrive after the last instant are not taken)
  for (int k = 0; k < kRejectReasons; ++k)
    if (const long n = goals_.rejected()[static_cast<std::size_t>(k)]; n > 0) {
      r.transport.goals_received += n;
      r.transport.goals_rejected[toString(static_cast<RejectReason>(k))] += n;
    }
  add(r.transport.rejected, statuses_.rejected());
  add(r.transport.rejected, hellos_.rejected());
  add(r.transport.rejected, goals_.rejected());
  r.transport.rejected_by["plant"] =
      total(statuses_.rejected()) + total(hellos_.rejected()) + total(goals_.rejected());
  RejectCounts own{};
  add(own, statuses_.rejected());
  add(own, hellos_.rejected());
  add(own, goals_.rejected());
  logRejected("plant", own);
}

}  // namespace

RunResult runDdsPlant(const Scenario& sc, const DdsTeamOptions& o, const ClosedLoopOptions& loop) {
  o.validate();
  o.stall.validate(sc.team().agents());
  DdsPlantSide plant(sc, o);
  ClosedLoopOptions measured_after = loop;
  measured_after.measure_cost_unit = false;  // below, with the agents gone
  RunResult r = simulateClosedLoop(sc, measured_after, plant);
  plant.finish(r);
  if (loop.measure_cost_unit) assignCostUnit(sc, r);
  return r;
}

}  // namespace cotrans
