// An independent participant that joins a running cotrans team's DDS domain and publishes forged
// samples (issue 17, docs/transport.md "Validation"). It uses the idlc-generated C types of
// idl/cotrans.idl directly through Cyclone's C API, not cotrans' DdsReader/DdsWriter: it learns
// the team's scenario digest from the plant's Hello and copies real samples off the wire, then
// republishes them broken in every way the validation must catch (oversized and empty
// sequences, wrong nq, one node, another horizon, NaN, a wrong or out-of-range sender, `done`
// from a non-plant writer, another scenario digest, garbage text, a team configuration that
// does not fit the team).
//
// Usage: forge_samples DOMAIN [ROUNDS] [WAIT_S]. Exit 0 when every round was published, 1 when
// the team's samples did not show up within WAIT_S seconds, 2 on a DDS error.
#include <dds/dds.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <thread>
#include <type_traits>
#include <vector>

#include "cotrans.h"

namespace {

using Clock = std::chrono::steady_clock;

[[noreturn]] void fail(const char* what, dds_return_t rc) {
  std::fprintf(stderr, "forge_samples: %s: %s\n", what, dds_strretcode(rc));
  std::exit(2);
}

dds_entity_t checked(dds_entity_t e, const char* what) {
  if (e < 0) fail(what, e);
  return e;
}

// the team's QoS (docs/transport.md, "QoS"), so that every reader matches this writer
dds_qos_t* teamQos(bool deadline) {
  dds_qos_t* q = dds_create_qos();
  dds_qset_reliability(q, DDS_RELIABILITY_RELIABLE, DDS_SECS(1));
  dds_qset_durability(q, DDS_DURABILITY_TRANSIENT_LOCAL);
  dds_qset_history(q, DDS_HISTORY_KEEP_LAST, 32);
  dds_qset_durability_service(q, 0, DDS_HISTORY_KEEP_LAST, 1, DDS_LENGTH_UNLIMITED,
                              DDS_LENGTH_UNLIMITED, DDS_LENGTH_UNLIMITED);
  if (deadline) dds_qset_deadline(q, DDS_SECS(1));
  dds_qset_liveliness(q, DDS_LIVELINESS_AUTOMATIC, DDS_MSECS(500));
  const dds_data_representation_id_t xcdr1 = DDS_DATA_REPRESENTATION_XCDR1;
  dds_qset_data_representation(q, 1, &xcdr1);
  return q;
}

struct Endpoint {
  dds_entity_t topic = 0, reader = 0, writer = 0;
};

Endpoint endpoint(dds_entity_t pp, const dds_topic_descriptor_t* d, const char* name,
                  bool deadline) {
  dds_qos_t* q = teamQos(deadline);
  Endpoint e;
  e.topic = checked(dds_create_topic(pp, d, name, q, nullptr), name);
  e.reader = checked(dds_create_reader(pp, e.topic, q, nullptr), name);
  e.writer = checked(dds_create_writer(pp, e.topic, q, nullptr), name);
  dds_delete_qos(q);
  return e;
}

// a DDS sequence over v's storage (not owned): dds_sequence_double or dds_sequence_long
template <class T>
auto seq(std::vector<T>& v) {
  static_assert(std::is_same_v<T, double> || std::is_same_v<T, int32_t>);
  std::conditional_t<std::is_same_v<T, double>, dds_sequence_double, dds_sequence_long> s;
  s._maximum = s._length = static_cast<uint32_t>(v.size());
  s._buffer = v.data();
  s._release = false;
  return s;
}

std::vector<double> copy(const dds_sequence_double& s) {
  return std::vector<double>(s._buffer, s._buffer + s._length);
}

// a real sample's values, kept after the loan is returned
struct PredictionCopy {
  cotrans_msg_dds__Prediction_ c{};
  std::vector<double> q, qd, x, v;
};
struct StateCopy {
  cotrans_msg_dds__MeasuredState_ c{};
  std::vector<double> x, u, x_des;
};
struct StatusCopy {
  cotrans_msg_dds__AgentStatus_ c{};
  std::vector<double> u;
};

template <class C, class F>
void takeAll(dds_entity_t reader, F&& f) {
  void* samples[16] = {nullptr};
  dds_sample_info_t infos[16];
  for (;;) {
    const dds_return_t n = dds_take(reader, samples, infos, 16, 16);
    if (n < 0) fail("take", n);
    for (int k = 0; k < n; ++k)
      if (infos[k].valid_data) f(*static_cast<const C*>(samples[k]));
    if (n > 0) dds_return_loan(reader, samples, n);
    if (n < 16) return;
  }
}

int sent = 0;
template <class C>
void publish(dds_entity_t writer, const C& c, const char* what) {
  const dds_return_t rc = dds_write(writer, &c);
  if (rc < 0) fail(what, rc);
  ++sent;
  std::printf("forged: %s\n", what);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: forge_samples DOMAIN [ROUNDS] [WAIT_S]\n");
    return 2;
  }
  const int domain = std::atoi(argv[1]);
  const int rounds = argc > 2 ? std::atoi(argv[2]) : 3;
  const double wait_s = argc > 3 ? std::atof(argv[3]) : 120.0;
  // the team's discovery: loopback, unicast peer 127.0.0.1, no multicast, no shared memory
  const std::string xml =
      "<CycloneDDS><Domain Id=\"any\"><General><Interfaces><NetworkInterface "
      "address=\"127.0.0.1\"/>"
      "</Interfaces><AllowMulticast>false</AllowMulticast></General><Discovery>"
      "<ParticipantIndex>auto</ParticipantIndex><MaxAutoParticipantIndex>60"
      "</MaxAutoParticipantIndex><Peers><Peer Address=\"127.0.0.1\"/></Peers></Discovery>"
      "<SharedMemory><Enable>false</Enable></SharedMemory></Domain></CycloneDDS>";
  const dds_entity_t dom =
      checked(dds_create_domain(static_cast<dds_domainid_t>(domain), xml.c_str()), "domain");
  const dds_entity_t pp = checked(
      dds_create_participant(static_cast<dds_domainid_t>(domain), nullptr, nullptr), "participant");
  const Endpoint pred =
      endpoint(pp, &cotrans_msg_dds__Prediction__desc, "rt/cotrans/prediction", true);
  const Endpoint state =
      endpoint(pp, &cotrans_msg_dds__MeasuredState__desc, "rt/cotrans/state", true);
  const Endpoint status =
      endpoint(pp, &cotrans_msg_dds__AgentStatus__desc, "rt/cotrans/status", true);
  const Endpoint hello = endpoint(pp, &cotrans_msg_dds__Hello__desc, "rt/cotrans/hello", false);

  // learn the team: the plant's digest, a leader plan, a measured state, an agent's status
  bool have_digest = false, have_pred = false, have_state = false, have_status = false;
  uint64_t digest = 0;
  PredictionCopy L;
  StateCopy S;
  StatusCopy A;
  const auto t0 = Clock::now();
  while (!(have_digest && have_pred && have_state && have_status)) {
    if (std::chrono::duration<double>(Clock::now() - t0).count() > wait_s) {
      std::fprintf(stderr, "forge_samples: no team on domain %d within %g s\n", domain, wait_s);
      dds_delete(dom);
      return 1;
    }
    takeAll<cotrans_msg_dds__Hello_>(hello.reader, [&](const cotrans_msg_dds__Hello_& h) {
      if (h.sender == -1) {
        digest = h.scenario_digest;
        have_digest = true;
      }
    });
    takeAll<cotrans_msg_dds__Prediction_>(pred.reader, [&](const cotrans_msg_dds__Prediction_& p) {
      if (p.sender != 0) return;
      L.c = p;
      // the configuration's lists are the loan's: the scenario's team (epoch 0, lists empty)
      L.c.epoch = 0;
      L.c.live = {};
      L.c.passive = {};
      L.q = copy(p.q_hat);
      L.qd = copy(p.qd_hat);
      L.x = copy(p.x_o1);
      L.v = copy(p.v_o1);
      have_pred = true;
    });
    takeAll<cotrans_msg_dds__MeasuredState_>(state.reader,
                                             [&](const cotrans_msg_dds__MeasuredState_& s) {
                                               if (s.done || s.x._length == 0) return;
                                               S.c = s;
                                               S.c.applied = {};  // (the loan's)
                                               S.c.x_des = {};
                                               S.x = copy(s.x);
                                               S.u = copy(s.u);
                                               S.x_des = copy(s.x_des);
                                               // instant 3: the plant had every agent's input
                                               // of instants 0-2, so every reader has bound each
                                               // sender id to its real writer (trust on first
                                               // use, docs/transport.md): forge after that, or a
                                               // valid copy from this writer could take an id
                                               // first from an agent still starting up
                                               if (s.sample >= 3) have_state = true;
                                             });
    takeAll<cotrans_msg_dds__AgentStatus_>(
        status.reader, [&](const cotrans_msg_dds__AgentStatus_& a) {
          A.c = a;
          A.c.solver_status = nullptr;  // the strings are the loan's: set below
          A.c.fallback = nullptr;
          A.c.rejected = {};
          A.c.u_plan = {};  // (the loan's; an empty plan is valid)
          A.c.epoch = 0;    // (the configuration's lists are the loan's: the scenario's team)
          A.c.live = {};
          A.c.passive = {};
          A.u = copy(a.u);
          have_status = true;
        });
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  std::printf("team found: digest 0x%016llx, leader plan of %u joints, %u nodes\n",
              static_cast<unsigned long long>(digest), L.c.nq,
              L.c.nq ? static_cast<unsigned>(L.q.size() / L.c.nq) : 0u);
  char solved[] = "solved", none[] = "none", garbage[] = "solved,\n<script>";
  char plant_name[] = "paper", forged_source[] = "forged.yaml";
  const double nan = std::nan("");
  const uint32_t nq = L.c.nq, m = L.c.m;

  for (int round = 0; round < rounds; ++round) {
    // --- predictions (agent --id 2 and 3 read the leader's) ---
    {
      // nq = 1000 with the real sequences, then with 5000-entry sequences
      auto c = L.c;
      std::vector<double> q = L.q, qd = L.qd, x = L.x, v = L.v;
      c.q_hat = seq(q), c.qd_hat = seq(qd), c.x_o1 = seq(x), c.v_o1 = seq(v);
      c.nq = 1000;
      publish(pred.writer, c, "prediction nq = 1000");
      std::vector<double> big(5000, 0.25), big2(5000, 0.25);
      c.q_hat = seq(big), c.qd_hat = seq(big2);
      publish(pred.writer, c, "prediction nq = 1000, 5000-entry q_hat");
      c = L.c;
      c.q_hat = seq(q), c.qd_hat = seq(qd), c.x_o1 = seq(x), c.v_o1 = seq(v);
      c.nq = 0;
      publish(pred.writer, c, "prediction nq = 0");
      // one node
      std::vector<double> q1(q.begin(), q.begin() + nq), qd1(qd.begin(), qd.begin() + nq),
          x1(x.begin(), x.begin() + m), v1(v.begin(), v.begin() + m);
      c = L.c;
      c.q_hat = seq(q1), c.qd_hat = seq(qd1), c.x_o1 = seq(x1), c.v_o1 = seq(v1);
      publish(pred.writer, c, "prediction with one node");
      // another horizon: one node more
      std::vector<double> qh = q, qdh = qd, xh = x, vh = v;
      qh.insert(qh.end(), q.end() - nq, q.end());
      qdh.insert(qdh.end(), qd.end() - nq, qd.end());
      xh.insert(xh.end(), x.end() - m, x.end());
      vh.insert(vh.end(), v.end() - m, v.end());
      c.q_hat = seq(qh), c.qd_hat = seq(qdh), c.x_o1 = seq(xh), c.v_o1 = seq(vh);
      publish(pred.writer, c, "prediction of another horizon");
      // NaN
      std::vector<double> qn = q;
      qn[1] = nan;
      c = L.c;
      c.q_hat = seq(qn), c.qd_hat = seq(qd), c.x_o1 = seq(x), c.v_o1 = seq(v);
      publish(pred.writer, c, "prediction with a NaN");
      // a well-formed leader plan from this (not the leader's) writer, shifted away
      std::vector<double> xs = x;
      for (double& e : xs) e += 0.5;
      c = L.c;
      c.q_hat = seq(q), c.qd_hat = seq(qd), c.x_o1 = seq(xs), c.v_o1 = seq(v);
      c.sequence_number += 1000000;
      c.sample += 1;
      publish(pred.writer, c, "prediction claiming the leader from a foreign writer");
      c.sender = 7;
      publish(pred.writer, c, "prediction from sender 7 (out of range)");
      c.sender = 1;
      publish(pred.writer, c, "prediction claiming agent 2 with the leader's layout");
      c.sender = 0;
      c.scenario_digest = digest + 1;
      publish(pred.writer, c, "prediction of another scenario digest");
      // a team configuration inconsistent with the team: agent 1 both live and passive
      std::vector<int32_t> live_bad = {0, 1, 2}, passive_bad = {0};
      c = L.c;
      c.q_hat = seq(q), c.qd_hat = seq(qd), c.x_o1 = seq(x), c.v_o1 = seq(v);
      c.epoch = 1;
      c.live = seq(live_bad);
      c.passive = seq(passive_bad);
      publish(pred.writer, c, "prediction with an inconsistent configuration");
    }
    // --- measured states (every agent reads them) ---
    {
      auto c = S.c;
      std::vector<double> x = S.x, u = S.u, x_des = S.x_des, empty, three = {0.1, 0.2, 0.3};
      c.x = seq(empty), c.u = seq(u), c.x_des = seq(x_des);
      publish(state.writer, c, "state with an empty x");
      c.x = seq(three);
      publish(state.writer, c, "state of length 3");
      std::vector<double> xn = x;
      xn[0] = nan;
      c.x = seq(xn);
      publish(state.writer, c, "state with a NaN");
      c.x = seq(x);
      c.sample += 1000;
      c.stamp += 100.0;
      publish(state.writer, c, "well-formed state from a foreign writer");
      c.done = true;
      publish(state.writer, c, "done = true from a foreign writer");
      c.done = false;
      c.scenario_digest = digest + 1;
      publish(state.writer, c, "state of another scenario digest");
    }
    // --- agent statuses (the plant applies their u) ---
    {
      auto c = A.c;
      c.solver_status = solved;
      c.fallback = none;
      std::vector<double> u = A.u, big(5000, 1.0), un = A.u;
      un[0] = nan;
      c.u = seq(big);
      publish(status.writer, c, "status with a 5000-entry u");
      c.u = seq(un);
      publish(status.writer, c, "status with a NaN u");
      c.u = seq(u);
      c.sample += 1;
      publish(status.writer, c, "well-formed status from a foreign writer");
      c.sender = 99;
      publish(status.writer, c, "status from sender 99 (out of range)");
      c.sender = A.c.sender;
      c.solver_status = garbage;
      publish(status.writer, c, "status with garbage text");
      c.solver_status = solved;
      c.scenario_digest = digest + 1;
      publish(status.writer, c, "status of another scenario digest");
      // epoch 1 with agent 3 passive and sending: its sender is not live in it
      std::vector<int32_t> live_bad = {0, 1}, passive_bad = {2};
      c.scenario_digest = digest;
      c.sender = 2;
      c.epoch = 1;
      c.live = seq(live_bad);
      c.passive = seq(passive_bad);
      publish(status.writer, c, "status from an agent passive in its configuration");
    }
    // --- announcements ---
    {
      cotrans_msg_dds__Hello_ h{};
      h.sender = 1;
      h.scenario_digest = digest + 1;
      h.scenario = plant_name;
      h.source = forged_source;
      publish(hello.writer, h, "hello of agent 2 on another scenario");
      h.sender = 50;
      h.scenario_digest = digest;
      publish(hello.writer, h, "hello from sender 50 (out of range)");
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(300));
  }
  std::printf("forged %d samples in %d rounds\n", sent, rounds);
  std::fflush(stdout);
  // let the reliable writers deliver before leaving
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  dds_delete(dom);
  return 0;
}
