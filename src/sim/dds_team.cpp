#include "cotrans/sim/dds_team.hpp"

#include <chrono>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

#include "cotrans/sim/decentralized_agent.hpp"

namespace cotrans {

namespace {

using Clock = std::chrono::steady_clock;

double secondsSince(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

constexpr const char* kStateTopic = "cotrans/state";
constexpr const char* kPredictionTopic = "cotrans/prediction";
constexpr const char* kStatusTopic = "cotrans/status";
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

AgentStatus statusOf(const AgentStepResult& r, int id, int j, double t) {
  AgentStatus s;
  s.sender = id;
  s.sample = j;
  s.stamp = t;
  s.u = r.u;
  s.solve_ms = 1e3 * r.solve.solve_time_s;
  s.preparation_ms = 1e3 * r.solve.preparation_time_s;
  s.feedback_ms = 1e3 * r.solve.feedback_time_s;
  s.iterations = r.solve.iterations;
  s.solver_status = toString(r.solve.status);
  s.fallback = r.fallback ? toString(r.fallback_kind) : toString(FallbackKind::kNone);
  s.tracking_residual = r.tracking_residual;
  s.infeasible = r.solve.status == SolveStatus::kInfeasible;
  s.leader_plan_infeasible = r.leader_plan_infeasible;
  return s;
}

constexpr const char* kHold = "hold";

// the plant's record of one agent's status: the same statistics recordStep keeps in process
void recordStatus(const AgentStatus& s, AgentRunStats& st, TransportStats& ts) {
  st.solve_ms.push_back(s.solve_ms);
  st.preparation_ms.push_back(s.preparation_ms);
  st.feedback_ms.push_back(s.feedback_ms);
  st.iterations.push_back(s.iterations);
  if (s.infeasible) ++st.infeasible;
  const bool hold = s.fallback == kHold;
  if (hold) {
    ++ts.agent_holds;
  } else if (s.fallback != toString(FallbackKind::kNone)) {
    ++st.failures;
    ++st.fallbacks;
    if (s.fallback == toString(FallbackKind::kBrake)) ++st.brakes;
  }
  if (s.leader_plan_infeasible) ++st.infeasible_leader_plans;
  st.status.push_back(s.solver_status);
  st.fallback.push_back(s.fallback);
  st.max_tracking_residual = std::max(st.max_tracking_residual, s.tracking_residual);
  st.tracking_residual.push_back(s.tracking_residual);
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

}  // namespace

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
}

std::atomic<bool>& ddsStopRequested() {
  static std::atomic<bool> stop{false};
  return stop;
}

int runDdsAgent(const Scenario& sc, int id, const DdsTeamOptions& o) {
  o.validate();
  const int N = sc.team.agents();
  const int m = sc.team.m();
  const std::string who = "agent " + std::to_string(id + 1);
  DecentralizedAgent agent(sc, id, makeSolver(o.solver, sc.solver));
  DdsParticipant participant(o.dds);
  const DdsQos qos = topicQos(o);
  DdsReader<MeasuredState> states(participant, kStateTopic, qos);
  DdsReader<Prediction> predictions(participant, kPredictionTopic, qos);
  DdsReader<AgentStatus> peers(participant, kStatusTopic, qos);
  DdsWriter<Prediction> prediction_out(participant, kPredictionTopic, qos);
  DdsWriter<AgentStatus> status_out(participant, kStatusTopic, qos);
  FaultyOutbox<Prediction> outbox(o.faults, id);
  const auto t0 = Clock::now();
  auto flush = [&] {
    outbox.flush(secondsSince(t0), [&](const Prediction& p) { prediction_out.write(p); });
  };
  PredictionInbox inbox;
  inbox.self = id;
  std::map<int, AgentStatus> peer_status;  // the newest status of every other agent
  auto drainPeers = [&] {
    for (AgentStatus& s : peers.take()) {
      if (s.sender == id) continue;
      auto it = peer_status.find(s.sender);
      if (it == peer_status.end() || s.sample >= it->second.sample) peer_status[s.sender] = s;
    }
  };
  int last_sample = -1;
  bool joined = false;
  int seen_duplicates = 0, seen_out_of_order = 0;
  for (;;) {
    // the newest measured state
    std::optional<MeasuredState> state;
    const auto wait0 = Clock::now();
    while (!state) {
      if (ddsStopRequested()) return 1;
      for (MeasuredState& s : states.take())
        if (s.sample > last_sample || s.done) state = std::move(s);
      if (state) break;
      flush();
      inbox.add(predictions.take());
      if (secondsSince(wait0) > o.timeout_s) throw timeoutError(who, "measured state", o.timeout_s);
      states.waitForData(kPoll);
    }
    if (state->done) {
      // leave the last predictions in the transport before exiting
      outbox.flush(1e300, [&](const Prediction& p) { prediction_out.write(p); });
      return 0;
    }
    const int j = state->sample;
    const double t = state->stamp;
    last_sample = j;
    if (!joined) {  // a (re)started process starts from the inputs applied so far
      if (state->u.size() == static_cast<Eigen::Index>(N) * m)
        agent.setInput(state->u.segment(static_cast<Eigen::Index>(id) * m, m));
      joined = true;
    }
    // the higher-priority agents' predictions of instant j, in priority order
    const auto recv0 = Clock::now();
    auto haveAll = [&] {
      for (int l = 0; l < id; ++l) {
        const Prediction* p = inbox.of(l);
        if (!p || p->sample < j) return false;
      }
      return true;
    };
    for (;;) {
      inbox.add(predictions.take());
      flush();
      if (haveAll()) break;
      if (ddsStopRequested()) return 1;
      const double waited = secondsSince(recv0);
      // until the first prediction of every higher-priority agent arrived (the team starts up,
      // the first solves take longest) the agent waits kStartupWait longer: there is no plan to
      // fall back on yet
      bool starting = false;
      for (int l = 0; l < id; ++l) starting = starting || inbox.of(l) == nullptr;
      if (o.lockstep) {
        if (waited > o.timeout_s)
          throw timeoutError(who, "prediction of instant " + std::to_string(j), o.timeout_s);
      } else if (waited >= id * o.agent_deadline_s + (starting ? kStartupWait : 0.0)) {
        break;
      }
      predictions.waitForData(kPoll);
    }
    drainPeers();
    int stale = 0, missing = 0;
    for (int l = 0; l < id; ++l) {
      const Prediction* p = inbox.of(l);
      if (!p || j - p->sample > o.max_prediction_age)
        ++missing;
      else if (p->sample < j)
        ++stale;
    }
    // a peer whose writer lost its liveliness (a dead process) holds the team, and so does a
    // peer that holds for its own reasons at this or the previous instant
    const std::set<int> dead = peers.notAliveSenders();
    bool follow = false;
    for (const auto& [l, s] : peer_status)
      if (s.holding && s.sample >= j - 1) follow = true;
    const bool own_hold = !o.lockstep && (missing > 0 || !dead.empty());
    AgentStatus status;
    const auto fresh = [&](int l) -> const Prediction* {
      const Prediction* p = inbox.of(l);
      return p && j - p->sample <= o.max_prediction_age ? p : nullptr;
    };
    if (own_hold || (!o.lockstep && follow)) {
      // the team holds: every agent steers the object to rest at the pose they all measure,
      // with every constraint of its FHOCP (the stale or missing plan is not used)
      const VecT<double> pose = agent.objectPose(state->x);
      const AgentStepResult r = agent.step(j, t, state->x, fresh, nullptr, &pose);
      status = statusOf(r, id, j, t);
      if (!r.fallback) status.fallback = kHold;
      status.holding = own_hold;
    } else {
      const AgentStepResult r = agent.step(j, t, state->x, fresh, inbox.of(0));
      status = statusOf(r, id, j, t);
    }
    status.stale_predictions = stale;
    status.missing_predictions = missing;
    outbox.send(agent.prediction(j, t), secondsSince(t0));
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
    status_out.write(status);
  }
}

RunResult runDdsPlant(const Scenario& sc, const DdsTeamOptions& o, const ClosedLoopOptions& loop) {
  o.validate();
  const int N = sc.team.agents();
  const int m = sc.team.m();
  DdsParticipant participant(o.dds);
  const DdsQos qos = topicQos(o);
  DdsWriter<MeasuredState> state_out(participant, kStateTopic, qos);
  DdsReader<AgentStatus> statuses(participant, kStatusTopic, qos);
  // every agent is there before the first instant
  const auto start = Clock::now();
  while (state_out.matchedReaders() < N || statuses.matchedWriters() < N) {
    if (ddsStopRequested()) throw std::runtime_error("plant: stopped before the agents joined");
    if (secondsSince(start) > o.timeout_s)
      throw std::runtime_error("plant: " + std::to_string(statuses.matchedWriters()) + " of " +
                               std::to_string(N) + " agents joined within " +
                               std::to_string(o.timeout_s) + " s");
    statuses.waitForData(0.01);
  }
  RunResult init;
  init.controller = "decentralized";
  init.solver = o.solver;
  init.agents.resize(static_cast<std::size_t>(N));
  for (int i = 0; i < N; ++i)
    init.agents[static_cast<std::size_t>(i)].role = i == 0 ? "leader" : "follower";
  init.transport.transport = "dds";
  init.transport.mode = o.lockstep ? "lockstep" : "real-time";
  init.transport.domain = o.dds.domain;
  // the robots' own brakes, for an instant without an input from their agent
  std::vector<std::unique_ptr<DecentralizedAgent>> brakes(static_cast<std::size_t>(N));
  std::set<int> lost;  // agents without an input at the last instant
  bool stopped = false;
  auto controller = [&](int j, double t, const Eigen::VectorXd& x, std::vector<VecT<double>>& u,
                        RunResult& res) {
    MeasuredState s;
    s.sample = j;
    s.stamp = t;
    s.x = x;
    s.u.resize(static_cast<Eigen::Index>(N) * m);
    for (int i = 0; i < N; ++i)
      s.u.segment(static_cast<Eigen::Index>(i) * m, m) = u[static_cast<std::size_t>(i)];
    state_out.write(s);
    std::map<int, AgentStatus> got;
    const auto t0 = Clock::now();
    for (;;) {
      for (AgentStatus& a : statuses.take())
        if (a.sample == j && a.sender >= 0 && a.sender < N) got[a.sender] = std::move(a);
      if (static_cast<int>(got.size()) == N) break;
      if (ddsStopRequested()) {
        stopped = true;
        break;
      }
      const double waited = secondsSince(t0);
      if (o.lockstep || j == 0) {  // the first instant: the agents' first solves take longer
        if (waited > o.timeout_s) {
          stopped = true;  // lock-step cannot go on without an agent
          break;
        }
      } else {
        // wait for the live agents only: a dead one is known through its lost liveliness
        const std::set<int> dead = statuses.notAliveSenders();
        bool all_live = true;
        for (int i = 0; i < N; ++i)
          if (!got.count(i) && !dead.count(i)) all_live = false;
        if (all_live || waited > o.input_timeout_s) break;
      }
      statuses.waitForData(kPoll);
    }
    bool hold = false;
    lost.clear();
    for (int i = 0; i < N; ++i) {
      const auto ui = static_cast<std::size_t>(i);
      const auto it = got.find(i);
      if (it != got.end()) {
        recordStatus(it->second, res.agents[ui], res.transport);
        u[ui] = it->second.u;
        hold = hold || it->second.fallback == kHold;
        continue;
      }
      // no input from agent i: its robot brakes on its own, within its bounds
      lost.insert(i);
      hold = true;
      if (!brakes[ui])
        brakes[ui] = std::make_unique<DecentralizedAgent>(sc, i, makeSolver(o.solver, sc.solver));
      brakes[ui]->setInput(u[ui]);
      u[ui] = brakes[ui]->brake(x).u;
      ++res.transport.plant_brakes;
      AgentRunStats& st = res.agents[ui];
      st.solve_ms.push_back(0.0);
      st.preparation_ms.push_back(0.0);
      st.feedback_ms.push_back(0.0);
      st.iterations.push_back(0);
      st.status.emplace_back("no-input");
      st.fallback.emplace_back("plant-brake");
      st.tracking_residual.push_back(0.0);
    }
    if (hold) ++res.transport.team_hold_samples;
    if (stopped && !res.plant_failed) {
      res.plant_failed = true;
      res.plant_error = ddsStopRequested() ? "stopped (signal)"
                                           : "lock-step: no input of instant " + std::to_string(j) +
                                                 " within " + std::to_string(o.timeout_s) + " s";
    }
  };
  RunResult r = simulateClosedLoop(sc, loop, controller, std::move(init));
  r.transport.liveliness_lost = statuses.livelinessLost();
  r.transport.deadlines_missed = statuses.deadlinesMissed();
  for (int i : lost) r.transport.lost_agents.push_back(i + 1);
  // the run is over: the agents exit, then the plant (its writer keeps the message until read)
  MeasuredState done;
  done.sample = r.steps;
  done.stamp = r.sim_time_s;
  done.done = true;
  state_out.write(done);
  const auto end0 = Clock::now();
  while (statuses.matchedWriters() > 0 && secondsSince(end0) < 5.0) statuses.waitForData(0.01);
  return r;
}

}  // namespace cotrans
