// libFuzzer target: the CDR decoding and validation of every message type the DDS processes
// receive (decodeSample, comm/dds.hpp: Cyclone's bounds-checking stream normalizer and
// deserializer, then validateSample). The first input byte picks the type (bits 0-1: Prediction,
// MeasuredState, AgentStatus, Hello; bit 3 set: Goal, the topic any ROS 2 node may write) and the
// receiver (bit 2: the paper team's shape, or capacities only); the rest is the serialized sample
// as the wire carries it (a 4-byte encapsulation header, then the XCDR1 payload). A rejection is
// the expected answer to bad input; a crash, a sanitizer report or an accepted sample that breaks
// the shape it was checked against is a finding. Build and run: fuzz/run.sh
// (docs/scenario-format.md, "Fuzzing").
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <span>

#include "cotrans/comm/dds.hpp"
#include "cotrans/comm/validation.hpp"

namespace {

// the paper team as a receiver sees it: 3 agents with 4 joints, m = 4, horizon 5
const cotrans::TeamShape& paperShape() {
  static const cotrans::TeamShape s = [] {
    cotrans::TeamShape t;
    t.digest = 0x0123456789abcdefULL;
    t.m = 4;
    t.nq = {4, 4, 4};
    t.nodes = {6, 6, 6};
    return t;
  }();
  return s;
}

void check(bool ok, const char* what) {
  if (ok) return;
  std::fprintf(stderr, "accepted sample breaks its shape: %s\n", what);
  std::abort();
}

bool finite(const Eigen::Ref<const Eigen::VectorXd>& v) {
  return v.allFinite();
}

// an accepted sample's team configuration (docs/transport.md, "Failover"): the scenario's team,
// or live and passive partitioning the agents, the sender live; returns the leader
int checkConfiguration(const cotrans::ConfigurationTag& c, int sender, int agents) {
  check(c.epoch >= 0, "configuration epoch");
  if (c.epoch == 0 && c.live.empty() && c.passive.empty()) return 0;
  check(static_cast<int>(c.live.size() + c.passive.size()) == agents && !c.live.empty(),
        "configuration size");
  int seen = 0;
  bool live_sender = false;
  for (int v : c.live) {
    check(v >= 0 && v < agents && !(seen & (1 << v)), "configuration live entry");
    seen |= 1 << v;
    live_sender = live_sender || v == sender;
  }
  for (int v : c.passive) {
    check(v >= 0 && v < agents && !(seen & (1 << v)), "configuration passive entry");
    seen |= 1 << v;
  }
  check(live_sender, "configuration sender live");
  return c.live.front();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  const int type = (data[0] & 8) != 0 ? 4 : data[0] & 3;
  const bool shaped = (data[0] & 4) != 0;
  const cotrans::TeamShape* shape = shaped ? &paperShape() : nullptr;
  const std::span<const std::uint8_t> bytes(data + 1, size - 1);
  const cotrans::TeamShape& s = paperShape();
  switch (type) {
    case 0: {
      cotrans::Prediction p;
      if (cotrans::decodeSample(bytes, shape, p)) return 0;
      if (shaped) {
        check(p.sender >= 0 && p.sender < s.agents(), "prediction sender");
        const auto nodes = static_cast<std::size_t>(s.nodes[static_cast<std::size_t>(p.sender)]);
        check(p.q_hat.size() == nodes && p.qd_hat.size() == nodes, "prediction nodes");
        for (const auto& q : p.q_hat) check(q.size() == 4 && finite(q), "prediction q_hat");
        const int leader = checkConfiguration(p.configuration, p.sender, s.agents());
        check(p.x_O.size() == (p.sender == leader ? nodes : 0u), "prediction x_o1 of the leader");
      }
      break;
    }
    case 1: {
      cotrans::MeasuredState m;
      if (cotrans::decodeSample(bytes, shape, m)) return 0;
      // the final `done` message may leave x empty (validateSample)
      if (shaped)
        check((m.done && m.x.size() == 0) || (m.x.size() == 24 && finite(m.x)), "measured state x");
      if (shaped)
        check((m.done && m.x_des.size() == 0) || (m.x_des.size() == 4 && finite(m.x_des)),
              "measured state x_des");
      if (shaped) check(m.applied.empty() || m.applied.size() == 3, "measured state applied");
      for (int k : m.applied) check(k >= 0 && k <= 4, "measured state applied entry");
      break;
    }
    case 2: {
      cotrans::AgentStatus a;
      if (cotrans::decodeSample(bytes, shape, a)) return 0;
      if (shaped) check(a.sender >= 0 && a.sender < s.agents(), "status sender");
      if (shaped) checkConfiguration(a.configuration, a.sender, s.agents());
      if (shaped) check(a.u.size() == 4 && a.u_plan.size() <= 5, "status u, u_plan");
      for (const auto& u : a.u_plan)
        check(u.size() == a.u.size() && finite(u), "status u_plan input");
      break;
    }
    case 3: {
      cotrans::Hello h;
      (void)cotrans::decodeSample(bytes, shape, h);
      break;
    }
    default: {
      cotrans::Goal g;
      if (cotrans::decodeSample(bytes, shape, g)) return 0;
      // only the capacity on the wire: the plant judges the values (checkGoal)
      check(g.x_des.size() <= 6, "goal capacity");
      break;
    }
  }
  return 0;
}
