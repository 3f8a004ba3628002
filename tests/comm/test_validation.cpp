// The validation of received samples (comm/validation.hpp): every forged sample of issue 17's
// table is rejected with its reason and field, a valid one passes, and the conversion never
// writes past the fixed-capacity vectors. Pure: no DDS.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <set>
#include <sstream>
#include <vector>

#include "cotrans/comm/validation.hpp"

namespace cotrans {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// three agents of 5, 6 and 7 joints, m = 3, horizon 4 (5 nodes)
TeamShape shape() {
  TeamShape s;
  s.digest = 0x1234abcd5678ef00ull;
  s.m = 3;
  s.nq = {5, 6, 7};
  s.nodes = {5, 5, 5};
  return s;
}

// a prediction of `sender` that fits shape(), its buffers owned here
struct PredictionCase {
  std::vector<double> q, qd, x, v;
  PredictionWire w;
  explicit PredictionCase(int sender) {
    const TeamShape s = shape();
    const int nq = s.nq[static_cast<std::size_t>(sender)];
    const int m = sender == 0 ? s.m : 0;
    q.assign(static_cast<std::size_t>(5 * nq), 0.1);
    qd.assign(q.size(), -0.2);
    x.assign(static_cast<std::size_t>(5 * m), 0.3);
    v.assign(x.size(), 0.0);
    w.sender = sender;
    w.sequence = 7;
    w.sample = 3;
    w.stamp = 0.3;
    w.nq = static_cast<std::uint32_t>(nq);
    w.m = static_cast<std::uint32_t>(m);
    w.scenario_digest = s.digest;
    bind();
  }
  void bind() {
    w.q_hat = q;
    w.qd_hat = qd;
    w.x_o1 = x;
    w.v_o1 = v;
  }
};

void expectRejected(const std::optional<Rejection>& r, RejectReason reason,
                    const std::string& field) {
  ASSERT_TRUE(r.has_value()) << "accepted, " << toString(reason) << " expected";
  EXPECT_EQ(r->reason, reason) << toString(r->reason) << ": " << r->field << ": " << r->detail;
  EXPECT_EQ(r->field, field) << r->detail;
  EXPECT_FALSE(r->detail.empty());
}

TEST(Validation, AValidPredictionOfTheLeaderAndOfAFollowerPasses) {
  const TeamShape s = shape();
  PredictionCase leader(0), follower(2);
  EXPECT_FALSE(validateSample(leader.w, &s));
  EXPECT_FALSE(validateSample(follower.w, &s));
  const Prediction p = toMessage(leader.w);
  ASSERT_EQ(p.q_hat.size(), 5u);
  EXPECT_EQ(p.q_hat[4].size(), 5);
  ASSERT_EQ(p.x_O.size(), 5u);
  EXPECT_EQ(p.x_O[0].size(), 3);
  EXPECT_EQ(p.scenario_digest, s.digest);
  EXPECT_TRUE(toMessage(follower.w).x_O.empty());
}

TEST(Validation, PredictionWithNq1000IsASizeError) {
  const TeamShape s = shape();
  PredictionCase c(0);
  c.w.nq = 1000;
  expectRejected(validateSample(c.w, &s), RejectReason::kSize, "nq");
  // and with sequences that would fill 1000-joint nodes: no scenario needed to refuse it
  c.q.assign(5000, 0.0);
  c.qd.assign(5000, 0.0);
  c.bind();
  expectRejected(validateSample(c.w, &s), RejectReason::kSize, "nq");
  expectRejected(validateSample(c.w, nullptr), RejectReason::kSize, "nq");
  EXPECT_THROW(toMessage(c.w), std::invalid_argument) << "never written into a VecJ";
}

TEST(Validation, PredictionWithNq0IsASizeError) {
  const TeamShape s = shape();
  PredictionCase c(0);
  c.w.nq = 0;
  expectRejected(validateSample(c.w, &s), RejectReason::kSize, "nq");
  expectRejected(validateSample(c.w, nullptr), RejectReason::kSize, "nq");
}

TEST(Validation, PredictionWithOneNodeOrAnotherHorizonIsASizeError) {
  const TeamShape s = shape();
  PredictionCase c(0);
  c.q.resize(5);
  c.qd.resize(5);
  c.x.resize(3);
  c.v.resize(3);
  c.bind();
  expectRejected(validateSample(c.w, &s), RejectReason::kSize, "q_hat");
  EXPECT_FALSE(validateSample(c.w, nullptr)) << "a consistent one-node plan fits the types";
  PredictionCase h(0);  // another horizon: 6 nodes
  h.q.resize(30, 0.0);
  h.qd.resize(30, 0.0);
  h.x.resize(18, 0.0);
  h.v.resize(18, 0.0);
  h.bind();
  expectRejected(validateSample(h.w, &s), RejectReason::kSize, "q_hat");
  PredictionCase qd(1);  // qd_hat of another length than q_hat
  qd.qd.pop_back();
  qd.bind();
  expectRejected(validateSample(qd.w, &s), RejectReason::kSize, "qd_hat");
  expectRejected(validateSample(qd.w, nullptr), RejectReason::kSize, "qd_hat");
}

TEST(Validation, PredictionWithANaNOrInfinityIsNonFinite) {
  const TeamShape s = shape();
  PredictionCase c(0);
  c.qd[7] = kNaN;
  expectRejected(validateSample(c.w, &s), RejectReason::kNonFinite, "qd_hat");
  expectRejected(validateSample(c.w, nullptr), RejectReason::kNonFinite, "qd_hat");
  PredictionCase x(0);
  x.v[0] = std::numeric_limits<double>::infinity();
  expectRejected(validateSample(x.w, &s), RejectReason::kNonFinite, "v_o1");
  PredictionCase t(1);
  t.w.stamp = kNaN;
  expectRejected(validateSample(t.w, &s), RejectReason::kNonFinite, "stamp");
}

TEST(Validation, PredictionSenderOutOfRangeOrAFollowerWithTheLeadersLayout) {
  const TeamShape s = shape();
  PredictionCase c(0);
  c.w.sender = 3;
  expectRejected(validateSample(c.w, &s), RejectReason::kSender, "sender");
  c.w.sender = -1;
  expectRejected(validateSample(c.w, &s), RejectReason::kSender, "sender");
  expectRejected(validateSample(c.w, nullptr), RejectReason::kSender, "sender");
  // agent 2 (sender 1) has 6 joints and sends no object plan
  PredictionCase f(0);
  f.w.sender = 1;
  expectRejected(validateSample(f.w, &s), RejectReason::kSize, "nq");
  PredictionCase g(1);
  g.x.assign(15, 0.0);
  g.v.assign(15, 0.0);
  g.w.m = 3;
  g.bind();
  expectRejected(validateSample(g.w, &s), RejectReason::kSize, "m");
}

TEST(Validation, PredictionOfAnotherScenarioIsRefusedOnItsDigestFirst) {
  const TeamShape s = shape();
  PredictionCase c(0);
  c.w.scenario_digest = s.digest + 1;
  c.w.nq = 1000;  // the digest is checked first
  const auto r = validateSample(c.w, &s);
  expectRejected(r, RejectReason::kScenarioDigest, "scenario_digest");
  EXPECT_NE(r->detail.find("0x1234abcd5678ef01"), std::string::npos) << r->detail;
  EXPECT_NE(r->detail.find("0x1234abcd5678ef00"), std::string::npos) << r->detail;
}

TEST(Validation, PredictionNegativeIndicesAreValueErrors) {
  const TeamShape s = shape();
  PredictionCase c(2);
  c.w.sample = -4;
  expectRejected(validateSample(c.w, &s), RejectReason::kValue, "sample");
  PredictionCase q(2);
  q.w.sequence = -1;
  expectRejected(validateSample(q.w, &s), RejectReason::kValue, "sequence_number");
}

struct StateCase {
  std::vector<double> x, u, x_des;
  std::vector<std::int32_t> applied;
  MeasuredStateWire w;
  StateCase() : x(36, 0.5), u(9, 1.0), x_des(3, 0.25), applied{0, 1, 2} {
    w.sample = 4;
    w.stamp = 0.4;
    w.scenario_digest = shape().digest;
    bind();
  }
  void bind() {
    w.x = x;
    w.u = u;
    w.x_des = x_des;
    w.applied = applied;
  }
};

TEST(Validation, MeasuredStateOfTheTeamsSizePassesAndAnEmptyOrShortXDoesNot) {
  const TeamShape s = shape();
  StateCase ok;
  EXPECT_FALSE(validateSample(ok.w, &s));
  EXPECT_EQ(toMessage(ok.w).x.size(), 36);
  StateCase empty;
  empty.x.clear();
  empty.bind();
  expectRejected(validateSample(empty.w, &s), RejectReason::kSize, "x");
  StateCase three;
  three.x.assign(3, 0.0);
  three.bind();
  expectRejected(validateSample(three.w, &s), RejectReason::kSize, "x");
  StateCase u;
  u.u.pop_back();
  u.bind();
  expectRejected(validateSample(u.w, &s), RejectReason::kSize, "u");
  // the goal in effect: m values, finite
  StateCase goal;
  goal.x_des.pop_back();
  goal.bind();
  expectRejected(validateSample(goal.w, &s), RejectReason::kSize, "x_des");
  goal.x_des.push_back(std::numeric_limits<double>::infinity());
  goal.bind();
  expectRejected(validateSample(goal.w, &s), RejectReason::kNonFinite, "x_des");
  // the plant's final message: done with x, u and x_des empty
  StateCase done;
  done.x.clear();
  done.u.clear();
  done.x_des.clear();
  done.w.done = true;
  done.bind();
  EXPECT_FALSE(validateSample(done.w, &s));
  done.x.assign(3, 0.0);
  done.bind();
  expectRejected(validateSample(done.w, &s), RejectReason::kSize, "x");
}

TEST(Validation, MeasuredStateSaysWhoseInputEachRobotHadOnePerAgentOrNone) {
  const TeamShape s = shape();
  StateCase ok;
  EXPECT_FALSE(validateSample(ok.w, &s));
  EXPECT_EQ(toMessage(ok.w).applied, (std::vector<int>{0, 1, 2}));
  StateCase none;  // not said
  none.applied.clear();
  none.bind();
  EXPECT_FALSE(validateSample(none.w, &s));
  EXPECT_TRUE(toMessage(none.w).applied.empty());
  StateCase two;
  two.applied = {0, 0};
  two.bind();
  expectRejected(validateSample(two.w, &s), RejectReason::kSize, "applied");
  StateCase passive;  // a dead agent's robot, passive (failover)
  passive.applied = {4, 0, 0};
  passive.bind();
  EXPECT_FALSE(validateSample(passive.w, &s));
  StateCase unknown;
  unknown.applied = {0, 5, 0};
  unknown.bind();
  expectRejected(validateSample(unknown.w, &s), RejectReason::kValue, "applied");
  expectRejected(validateSample(unknown.w, nullptr), RejectReason::kValue, "applied");
  StateCase negative;
  negative.applied = {-1, 0, 0};
  negative.bind();
  expectRejected(validateSample(negative.w, &s), RejectReason::kValue, "applied");
  StateCase huge;
  huge.applied.assign(5000, 0);
  huge.bind();
  expectRejected(validateSample(huge.w, nullptr), RejectReason::kSize, "applied");
}

TEST(Validation, MeasuredStateWithANaNOrAnotherDigestIsRejected) {
  const TeamShape s = shape();
  StateCase n;
  n.x[20] = kNaN;
  expectRejected(validateSample(n.w, &s), RejectReason::kNonFinite, "x");
  expectRejected(validateSample(n.w, nullptr), RejectReason::kNonFinite, "x");
  StateCase d;
  d.w.scenario_digest = 1;
  expectRejected(validateSample(d.w, &s), RejectReason::kScenarioDigest, "scenario_digest");
  StateCase neg;
  neg.w.sample = -1;
  expectRejected(validateSample(neg.w, &s), RejectReason::kValue, "sample");
}

struct StatusCase {
  std::vector<double> u, u_plan;
  std::vector<std::int32_t> rejected;
  AgentStatusWire w;
  StatusCase() : u(3, 0.5), u_plan(4 * 3, 0.25), rejected(kRejectReasons, 0) {
    w.fields.sender = 1;
    w.fields.sample = 2;
    w.fields.stamp = 0.2;
    w.fields.solver_status = "solved";
    w.fields.fallback = "none";
    w.fields.scenario_digest = shape().digest;
    bind();
  }
  void bind() {
    w.u = u;
    w.u_plan = u_plan;
    w.rejected = rejected;
  }
};

TEST(Validation, AgentStatusWithA5000EntryUOrANaNUIsRejected) {
  const TeamShape s = shape();
  StatusCase ok;
  EXPECT_FALSE(validateSample(ok.w, &s));
  EXPECT_EQ(toMessage(ok.w).u.size(), 3);
  StatusCase big;
  big.u.assign(5000, 1.0);
  big.bind();
  expectRejected(validateSample(big.w, &s), RejectReason::kSize, "u");
  expectRejected(validateSample(big.w, nullptr), RejectReason::kSize, "u");
  EXPECT_THROW(toMessage(big.w), std::invalid_argument) << "never written into a VecT";
  StatusCase nan;
  nan.u[1] = kNaN;
  expectRejected(validateSample(nan.w, &s), RejectReason::kNonFinite, "u");
  StatusCase t;
  t.w.fields.solve_ms = std::numeric_limits<double>::infinity();
  expectRejected(validateSample(t.w, &s), RejectReason::kNonFinite, "solve_ms");
}

TEST(Validation, AgentStatusSenderDigestCountersAndTextAreChecked) {
  const TeamShape s = shape();
  StatusCase out;
  out.w.fields.sender = 99;
  expectRejected(validateSample(out.w, &s), RejectReason::kSender, "sender");
  StatusCase d;
  d.w.fields.scenario_digest = 0;
  expectRejected(validateSample(d.w, &s), RejectReason::kScenarioDigest, "scenario_digest");
  StatusCase c;
  c.w.fields.dropped = -3;
  expectRejected(validateSample(c.w, &s), RejectReason::kValue, "dropped");
  StatusCase r;
  r.rejected.assign(kRejectReasons + 1, 0);
  r.bind();
  expectRejected(validateSample(r.w, &s), RejectReason::kSize, "rejected");
  StatusCase rn;
  rn.rejected[2] = -1;
  expectRejected(validateSample(rn.w, &s), RejectReason::kValue, "rejected");
  StatusCase text;
  text.w.fields.solver_status = "solved,\n<x>";
  expectRejected(validateSample(text.w, &s), RejectReason::kValue, "solver_status");
  StatusCase unknown;
  unknown.w.fields.fallback = "teleport";
  expectRejected(validateSample(unknown.w, &s), RejectReason::kValue, "fallback");
  StatusCase hold;
  hold.w.fields.fallback = "hold";
  EXPECT_FALSE(validateSample(hold.w, &s));
  // an agent sends the sources of its own inputs only (agent/run_stats.hpp); the plant's are
  // the plant's to record
  for (const char* own : {"none", "recovery", "shifted-plan", "brake", "hold"}) {
    StatusCase agents;
    agents.w.fields.fallback = own;
    EXPECT_FALSE(validateSample(agents.w, &s)) << own;
  }
  for (const char* plants : {"plan-keeper", "plant-stop", "plant-brake", "passive"}) {
    StatusCase plant;
    plant.w.fields.fallback = plants;
    expectRejected(validateSample(plant.w, &s), RejectReason::kValue, "fallback");
  }
}

TEST(Validation, AgentStatusPlanIsWholeInputsWithinTheHorizonAndFinite) {
  const TeamShape s = shape();  // horizon N = 4 (5 nodes), m = 3
  StatusCase ok;
  EXPECT_FALSE(validateSample(ok.w, &s));
  const AgentStatus a = toMessage(ok.w);
  ASSERT_EQ(a.u_plan.size(), 4u);
  EXPECT_EQ(a.u_plan[3].size(), 3);
  EXPECT_EQ(a.u_plan[3](2), 0.25);
  StatusCase none;  // an agent without a plan (it braked)
  none.u_plan.clear();
  none.bind();
  EXPECT_FALSE(validateSample(none.w, &s));
  EXPECT_TRUE(toMessage(none.w).u_plan.empty());
  StatusCase shorter;  // a shifted plan: fewer inputs left
  shorter.u_plan.assign(2 * 3, 0.0);
  shorter.bind();
  EXPECT_FALSE(validateSample(shorter.w, &s));
  StatusCase longer;
  longer.u_plan.assign(5 * 3, 0.0);
  longer.bind();
  expectRejected(validateSample(longer.w, &s), RejectReason::kSize, "u_plan");
  StatusCase partial;
  partial.u_plan.assign(7, 0.0);
  partial.bind();
  expectRejected(validateSample(partial.w, &s), RejectReason::kSize, "u_plan");
  expectRejected(validateSample(partial.w, nullptr), RejectReason::kSize, "u_plan");
  EXPECT_THROW(toMessage(partial.w), std::invalid_argument);
  StatusCase huge;
  huge.u_plan.assign(3 * 20000, 0.0);
  huge.bind();
  expectRejected(validateSample(huge.w, nullptr), RejectReason::kSize, "u_plan");
  StatusCase nan;
  nan.u_plan[7] = kNaN;
  expectRejected(validateSample(nan.w, &s), RejectReason::kNonFinite, "u_plan");
  StatusCase inf;
  inf.u_plan[0] = -std::numeric_limits<double>::infinity();
  expectRejected(validateSample(inf.w, nullptr), RejectReason::kNonFinite, "u_plan");
}

TEST(Validation, HelloSenderAndTextAreChecked) {
  const TeamShape s = shape();
  Hello h;
  h.sender = -1;
  h.scenario = "paper";
  h.source = "scenarios/paper.yaml";
  h.scenario_digest = 5;  // a Hello's digest is the receiver's business
  EXPECT_FALSE(validateSample(h, &s));
  h.sender = 2;
  EXPECT_FALSE(validateSample(h, &s));
  h.sender = 3;
  expectRejected(validateSample(h, &s), RejectReason::kSender, "sender");
  h.sender = -2;
  expectRejected(validateSample(h, nullptr), RejectReason::kSender, "sender");
  h.sender = 0;
  h.source = "a\x1b[2Jb";
  expectRejected(validateSample(h, &s), RejectReason::kValue, "source");
}

TEST(Validation, ASenderIdBelongsToItsFirstWriterUntilThatOneIsGone) {
  SenderBinding b;
  std::set<std::uint64_t> gone;
  const auto isGone = [&](std::uint64_t w) { return gone.count(w) > 0; };
  EXPECT_FALSE(b.check(0, 100, isGone));  // the leader's writer
  EXPECT_FALSE(b.check(0, 100, isGone));
  EXPECT_FALSE(b.check(-1, 200, isGone));  // the plant's writer
  // another writer claiming the leader, or `done` from anyone but the plant
  expectRejected(b.check(0, 300, isGone), RejectReason::kWriter, "sender");
  expectRejected(b.check(-1, 300, isGone), RejectReason::kWriter, "sender");
  EXPECT_FALSE(b.check(1, 300, isGone)) << "a free id is taken by its first writer";
  // the leader's writer lost its liveliness: the next writer takes the id over (a restart)
  gone.insert(100);
  EXPECT_FALSE(b.check(0, 400, isGone));
  EXPECT_EQ(b.writerOf(0), 400u);
  EXPECT_FALSE(b.check(0, 400, isGone));
  // it was a lapse (a lease missed under load): the leader is back and takes its id back
  gone.clear();
  EXPECT_FALSE(b.check(0, 100, isGone));
  EXPECT_EQ(b.writerOf(0), 100u);
  expectRejected(b.check(0, 400, isGone), RejectReason::kWriter, "sender");
  // the leader died for good, and so did the stand-in: a third writer (a restart) takes it
  gone = {100, 400};
  EXPECT_FALSE(b.check(0, 300, isGone));
  EXPECT_EQ(b.writerOf(0), 300u);
}

TEST(Validation, RejectLogCountsEveryRejectionAndLogsEachReasonOnce) {
  std::ostringstream log;
  RejectLog l("agent 2", "rt/cotrans/prediction", &log);
  const TeamShape s = shape();
  PredictionCase a(0), b(0), c(0);
  a.w.nq = 1000;
  b.w.nq = 0;
  c.q[0] = kNaN;
  for (PredictionCase* p : {&a, &b, &c}) l.record(*validateSample(p->w, &s), p->w.sender);
  EXPECT_EQ(l.counts()[static_cast<std::size_t>(RejectReason::kSize)], 2);
  EXPECT_EQ(l.counts()[static_cast<std::size_t>(RejectReason::kNonFinite)], 1);
  EXPECT_EQ(l.total(), 3);
  const std::string text = log.str();
  EXPECT_EQ(std::count(text.begin(), text.end(), '\n'), 2) << text;
  EXPECT_NE(text.find("agent 2: dropped a sample on rt/cotrans/prediction (claimed sender: "
                      "agent 1): nq: 1000"),
            std::string::npos)
      << text;
  EXPECT_NE(text.find("reason non_finite"), std::string::npos) << text;
}

TEST(Validation, ReasonNamesAreStable) {
  const char* names[kRejectReasons] = {"malformed", "scenario_digest", "sender", "writer",
                                       "size",      "non_finite",      "value",  "configuration"};
  for (int k = 0; k < kRejectReasons; ++k)
    EXPECT_STREQ(toString(static_cast<RejectReason>(k)), names[k]);
}

// a prediction of `sender` in a configuration: its x_o1 and v_o1 when it leads it
struct ConfiguredPrediction : PredictionCase {
  std::vector<std::int32_t> live, passive;
  ConfiguredPrediction(int sender, int epoch, std::vector<std::int32_t> l,
                       std::vector<std::int32_t> p, bool leads)
      : PredictionCase(sender), live(std::move(l)), passive(std::move(p)) {
    x.assign(leads ? 5u * 3u : 0u, 0.3);
    v.assign(x.size(), 0.0);
    w.m = leads ? 3u : 0u;
    w.epoch = epoch;
    bind();
    w.live = live;
    w.passive = passive;
  }
};

TEST(Validation, AConfigurationAfterAFailoverPassesAndItsLeaderSendsTheObjectPlan) {
  const TeamShape s = shape();
  // epoch 1 after the leader's death: agent 1 (0-based) leads, 2 follows, 0 passive
  ConfiguredPrediction lead(1, 1, {1, 2}, {0}, true), follow(2, 1, {1, 2}, {0}, false);
  EXPECT_FALSE(validateSample(lead.w, &s));
  EXPECT_FALSE(validateSample(follow.w, &s));
  const Prediction p = toMessage(lead.w);
  EXPECT_EQ(p.configuration.epoch, 1);
  EXPECT_EQ(p.configuration.live, (std::vector<int>{1, 2}));
  EXPECT_EQ(p.configuration.passive, (std::vector<int>{0}));
  EXPECT_EQ(p.x_O.size(), 5u);
  // the scenario's team, written out or left empty
  ConfiguredPrediction full(0, 0, {0, 1, 2}, {}, true), empty(0, 0, {}, {}, true);
  EXPECT_FALSE(validateSample(full.w, &s));
  EXPECT_FALSE(validateSample(empty.w, &s));
  // after the rejoin of 0 as the lowest-priority follower: epoch 2, nobody passive
  ConfiguredPrediction rejoined(0, 2, {1, 2, 0}, {}, false);
  EXPECT_FALSE(validateSample(rejoined.w, &s));
  // a follower at epoch 1 sends no object plan, and the new leader must
  ConfiguredPrediction follower_with_plan(2, 1, {1, 2}, {0}, true);
  expectRejected(validateSample(follower_with_plan.w, &s), RejectReason::kSize, "m");
  ConfiguredPrediction new_leader_without_plan(1, 1, {1, 2}, {0}, false);
  expectRejected(validateSample(new_leader_without_plan.w, &s), RejectReason::kSize, "m");
}

TEST(Validation, AConfigurationInconsistentWithTheTeamIsDroppedAsConfiguration) {
  const TeamShape s = shape();
  struct Bad {
    int sender, epoch;
    std::vector<std::int32_t> live, passive;
    const char* field;
  };
  const Bad bad[] = {
      {1, -1, {1, 2}, {0}, "epoch"},   // negative epoch
      {1, 1, {1, 2}, {}, "live"},      // agent 0 missing
      {1, 1, {1, 2, 0}, {0}, "live"},  // agent 0 twice (live and passive)
      {1, 1, {1, 2, 3}, {}, "live"},   // agent 3 is not one of 0..2
      {1, 1, {}, {0, 1, 2}, "live"},   // nobody live
      {1, 2, {1}, {2, 0}, "passive"},  // passive not ascending
      {1, 1, {1}, {0, 2}, "passive"},  // two deaths in one epoch
      {1, 0, {1, 0, 2}, {}, "live"},   // epoch 0 is the scenario's order
      {2, 1, {1, 0}, {2}, "live"},     // the sender is passive in its own configuration
      {1, 1, {1, 1, 2}, {}, "live"},   // agent 1 twice
  };
  for (const Bad& b : bad) {
    const bool leads = !b.live.empty() && b.live.front() == b.sender;
    ConfiguredPrediction c(b.sender, b.epoch, b.live, b.passive, leads);
    SCOPED_TRACE(testing::Message() << "epoch " << b.epoch << ", field " << b.field);
    expectRejected(validateSample(c.w, &s), RejectReason::kConfiguration, b.field);
    // the status carries the same check
    StatusCase st;
    st.w.fields.sender = b.sender;
    st.w.fields.configuration.epoch = b.epoch;
    st.w.live = c.live;
    st.w.passive = c.passive;
    expectRejected(validateSample(st.w, &s), RejectReason::kConfiguration, b.field);
  }
  // without a scenario only what the conversion needs: non-negative, bounded
  ConfiguredPrediction negative(1, 1, {1, -2}, {0}, true);
  expectRejected(validateSample(negative.w, nullptr), RejectReason::kConfiguration, "live");
  ConfiguredPrediction other_team(1, 1, {1, 2, 3, 4}, {0}, true);
  EXPECT_FALSE(validateSample(other_team.w, nullptr));
}

TEST(Validation, AnAgentStatusCarriesItsConfiguration) {
  const TeamShape s = shape();
  StatusCase st;
  const std::vector<std::int32_t> live = {1, 2}, passive = {0};
  st.w.fields.configuration.epoch = 1;
  st.w.live = live;
  st.w.passive = passive;
  EXPECT_FALSE(validateSample(st.w, &s));
  const AgentStatus a = toMessage(st.w);
  EXPECT_EQ(a.configuration.epoch, 1);
  EXPECT_EQ(a.configuration.live, (std::vector<int>{1, 2}));
  EXPECT_EQ(a.configuration.passive, (std::vector<int>{0}));
}

}  // namespace
}  // namespace cotrans
