// The DDS layer (src/comm/dds.cpp): messages round-trip over loopback, the bytes on the wire
// follow the ROS 2 CDR layout of the shipped .msg files, and liveliness reports a writer that
// goes away.
#include <gtest/gtest.h>

#include <chrono>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <sstream>
#include <string>
#include <thread>
#include <variant>

#include "cotrans/comm/dds.hpp"
#include "cotrans/comm/wire_size.hpp"
#include "cotrans/io/scenario_yaml.hpp"
#include "cotrans/sim/dds_team.hpp"

namespace cotrans {
namespace {

// Each test its own domain, apart from the apps tests' (20..40). COTRANS_TEST_DDS_DOMAIN_OFFSET
// shifts them all, so a second copy of these tests (the TSan build's, tests/sanitizers) can run
// at the same time as the release build's without their samples crossing; a negative domain
// stays negative (the invalid-domain check).
int domainOffset() {
  const char* env = std::getenv("COTRANS_TEST_DDS_DOMAIN_OFFSET");
  if (env == nullptr || *env == '\0') return 0;
  char* end = nullptr;
  const long v = std::strtol(env, &end, 10);
  if (*end != '\0' || v < 0 || v > 180) {
    ADD_FAILURE() << "COTRANS_TEST_DDS_DOMAIN_OFFSET: an integer in [0, 180] expected, got '" << env
                  << "'";
    return 0;
  }
  return static_cast<int>(v);
}

DdsConfig config(int domain) {
  DdsConfig c;
  c.domain = domain < 0 ? domain : domain + domainOffset();
  return c;
}

Prediction samplePrediction() {
  Prediction p;
  p.sender = 2;
  p.sequence = 0x0102030405060708L;
  p.sample = 17;
  p.stamp = 1.7;
  for (int k = 0; k < 3; ++k) {
    VecJ<double> q(4), qd(4);
    for (int c = 0; c < 4; ++c) {
      q(c) = 0.5 * k + 0.125 * c;
      qd(c) = -0.25 * k + c;
    }
    p.q_hat.push_back(q);
    p.qd_hat.push_back(qd);
    VecT<double> x(3), v(3);
    x << 1.0 + k, 2.0, 0.5;
    v << 0.1 * k, -0.2, 0.3;
    p.x_O.push_back(x);
    p.v_O.push_back(v);
  }
  p.scenario_digest = 0xfedcba9876543210ull;
  return p;
}

template <class T>
std::vector<T> receive(DdsReader<T>& r, std::size_t n, double timeout_s = 5.0) {
  std::vector<T> got;
  const auto t0 = std::chrono::steady_clock::now();
  while (got.size() < n &&
         std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() < timeout_s) {
    r.waitForData(0.05);
    for (T& m : r.take()) got.push_back(std::move(m));
  }
  return got;
}

template <class T>
std::vector<std::vector<std::uint8_t>> receiveBytes(DdsReader<T>& r, double timeout_s = 5.0) {
  const auto t0 = std::chrono::steady_clock::now();
  while (std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() < timeout_s) {
    r.waitForData(0.05);
    auto b = r.takeSerialized();
    if (!b.empty()) return b;
  }
  return {};
}

template <class W, class R>
void waitMatched(const W& w, const R& r) {
  const auto t0 = std::chrono::steady_clock::now();
  while ((w.matchedReaders() < 1 || r.matchedWriters() < 1) &&
         std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() < 5.0)
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
}

// ---- an independent decoder of ROS 2's CDR (XCDR1, little endian) driven by a .msg file ----

using Value = std::variant<long long, double, bool, std::string, std::vector<double>>;

struct Field {
  std::string type, name;
};

std::vector<Field> msgFields(const std::string& file) {
  std::ifstream f(std::string(COTRANS_SOURCE_DIR) + "/ros2/cotrans/msg/" + file);
  EXPECT_TRUE(f.good()) << file;
  std::vector<Field> fields;
  std::string line;
  while (std::getline(f, line)) {
    line = line.substr(0, line.find('#'));
    std::istringstream s(line);
    Field fd;
    if (s >> fd.type >> fd.name) fields.push_back(fd);
  }
  return fields;
}

class CdrDecoder {
 public:
  explicit CdrDecoder(const std::vector<std::uint8_t>& b) : b_(b) {}
  // CDR aligns a primitive of size s to a multiple of s from the start of the payload (after
  // the 4-byte encapsulation header)
  void align(std::size_t s) {
    while ((pos_ - 4) % s != 0) {
      EXPECT_EQ(b_.at(pos_), 0) << "non-zero padding at byte " << pos_;
      ++pos_;
    }
  }
  template <class T>
  T read() {
    align(sizeof(T));
    T v;
    EXPECT_LE(pos_ + sizeof(T), b_.size());
    std::memcpy(&v, b_.data() + pos_, sizeof(T));  // this machine is little endian, as the wire
    pos_ += sizeof(T);
    return v;
  }
  Value field(const std::string& type) {
    if (type == "int32") return static_cast<long long>(read<std::int32_t>());
    if (type == "uint32") return static_cast<long long>(read<std::uint32_t>());
    if (type == "int64") return static_cast<long long>(read<std::int64_t>());
    if (type == "uint64") return static_cast<long long>(read<std::uint64_t>());
    if (type == "float64") return read<double>();
    if (type == "bool") return read<std::uint8_t>() != 0;
    if (type == "string") {
      const std::uint32_t n = read<std::uint32_t>();  // length including the terminating NUL
      std::string s(reinterpret_cast<const char*>(b_.data() + pos_), n - 1);
      EXPECT_EQ(b_.at(pos_ + n - 1), 0);
      pos_ += n;
      return s;
    }
    if (type == "float64[]") {
      const std::uint32_t n = read<std::uint32_t>();
      std::vector<double> v;
      for (std::uint32_t k = 0; k < n; ++k) v.push_back(read<double>());
      return v;
    }
    if (type == "int32[]") {
      const std::uint32_t n = read<std::uint32_t>();
      std::vector<double> v;
      for (std::uint32_t k = 0; k < n; ++k) v.push_back(read<std::int32_t>());
      return v;
    }
    ADD_FAILURE() << "type " << type << " not handled by the test";
    return 0LL;
  }
  std::map<std::string, Value> decode(const std::vector<Field>& fields) {
    // encapsulation: CDR_LE (0x0001), options (the low two bits: the padding at the end)
    EXPECT_GE(b_.size(), 4u);
    EXPECT_EQ(b_[0], 0x00);
    EXPECT_EQ(b_[1], 0x01);
    pos_ = 4;
    std::map<std::string, Value> out;
    for (const Field& f : fields) out[f.name] = field(f.type);
    const std::size_t padding = b_[3] & 3u;
    EXPECT_EQ(pos_ + padding, b_.size()) << "every byte is a field of the .msg";
    return out;
  }
  std::size_t position() const { return pos_; }

 private:
  const std::vector<std::uint8_t>& b_;
  std::size_t pos_ = 0;
};

std::vector<double> flat(const std::vector<VecJ<double>>& v) {
  std::vector<double> f;
  for (const auto& x : v) f.insert(f.end(), x.data(), x.data() + x.size());
  return f;
}
std::vector<double> flatT(const std::vector<VecT<double>>& v) {
  std::vector<double> f;
  for (const auto& x : v) f.insert(f.end(), x.data(), x.data() + x.size());
  return f;
}

TEST(Dds, TopicsAndTypesFollowTheRos2Naming) {
  DdsParticipant p(config(41));
  DdsQos q;
  DdsWriter<Prediction> w(p, "cotrans/prediction", q);
  DdsWriter<MeasuredState> s(p, "cotrans/state", q);
  DdsWriter<AgentStatus> a(p, "cotrans/status", q);
  EXPECT_EQ(w.topicName(), "rt/cotrans/prediction");
  EXPECT_EQ(w.typeName(), "cotrans::msg::dds_::Prediction_");
  EXPECT_EQ(s.typeName(), "cotrans::msg::dds_::MeasuredState_");
  EXPECT_EQ(a.typeName(), "cotrans::msg::dds_::AgentStatus_");
}

TEST(Dds, PredictionRoundTripsBitExactOverLoopback) {
  DdsParticipant p(config(42));
  DdsQos q;
  DdsWriter<Prediction> w(p, "cotrans/prediction", q);
  DdsReader<Prediction> r(p, "cotrans/prediction", q);
  const Prediction sent = samplePrediction();
  w.write(sent);
  const std::vector<Prediction> got = receive(r, 1);
  ASSERT_EQ(got.size(), 1u);
  const Prediction& g = got.front();
  EXPECT_EQ(g.sender, sent.sender);
  EXPECT_EQ(g.sequence, sent.sequence);
  EXPECT_EQ(g.sample, sent.sample);
  EXPECT_EQ(g.stamp, sent.stamp);
  ASSERT_EQ(g.q_hat.size(), sent.q_hat.size());
  ASSERT_EQ(g.x_O.size(), sent.x_O.size());
  for (std::size_t k = 0; k < sent.q_hat.size(); ++k) {
    EXPECT_TRUE(g.q_hat[k] == sent.q_hat[k]);
    EXPECT_TRUE(g.qd_hat[k] == sent.qd_hat[k]);
    EXPECT_TRUE(g.x_O[k] == sent.x_O[k]);
    EXPECT_TRUE(g.v_O[k] == sent.v_O[k]);
  }
}

TEST(Dds, LateJoinerGetsTheNewestSampleThroughTransientLocal) {
  DdsParticipant p(config(43));
  DdsQos q;
  DdsWriter<MeasuredState> w(p, "cotrans/state", q);
  for (int j = 0; j < 6; ++j) {
    MeasuredState s;
    s.sample = j;
    s.x = Eigen::VectorXd::Constant(3, j);
    w.write(s);
  }
  DdsReader<MeasuredState> late(p, "cotrans/state", q);
  const std::vector<MeasuredState> got = receive(late, 1);
  ASSERT_EQ(got.size(), 1u);
  EXPECT_EQ(got.front().sample, 5);
  EXPECT_TRUE(got.front().x == Eigen::VectorXd::Constant(3, 5));
}

// wireSize (comm/wire_size.hpp), which in-process runs count, is the size Cyclone serializes:
// a leader's and a follower's prediction, odd node sizes (alignment after 4-byte lengths), and a
// configuration after a failover
TEST(Dds, WireSizeIsTheSerializedSize) {
  DdsParticipant p(config(44));
  DdsQos q;
  DdsWriter<Prediction> w(p, "cotrans/prediction_size", q);
  DdsReader<Prediction> r(p, "cotrans/prediction_size", q);
  waitMatched(w, r);
  std::vector<Prediction> cases(4, samplePrediction());
  cases[1].x_O.clear();  // a follower's
  cases[1].v_O.clear();
  cases[2].q_hat.assign(5, VecJ<double>::Constant(3, 0.5));  // 15 values, 3 joints
  cases[2].qd_hat.assign(5, VecJ<double>::Constant(3, -0.5));
  cases[2].x_O.assign(5, VecT<double>::Constant(1, 2.0));
  cases[2].v_O.assign(5, VecT<double>::Constant(1, 0.0));
  cases[3].configuration = ConfigurationTag{2, {1, 2}, {0}};
  for (std::size_t c = 0; c < cases.size(); ++c) {
    SCOPED_TRACE("case " + std::to_string(c));
    w.write(cases[c]);
    const auto bytes = receiveBytes(r);
    ASSERT_EQ(bytes.size(), 1u);
    EXPECT_EQ(bytes.front().size(), wireSize(cases[c]));
  }
  EXPECT_GT(wireSize(cases[0]), wireSize(cases[1]));  // the leader's carries x_O1 and v_O1
}

TEST(Dds, CapturedPredictionDecodesByteByByteAgainstTheRos2Msg) {
  DdsParticipant p(config(44));
  DdsQos q;
  DdsWriter<Prediction> w(p, "cotrans/prediction", q);
  DdsReader<Prediction> r(p, "cotrans/prediction", q);
  waitMatched(w, r);
  const Prediction sent = samplePrediction();
  w.write(sent);
  const auto bytes = receiveBytes(r);
  ASSERT_EQ(bytes.size(), 1u);
  CdrDecoder d(bytes.front());
  auto v = d.decode(msgFields("Prediction.msg"));
  EXPECT_EQ(std::get<long long>(v["sender"]), 2);
  EXPECT_EQ(std::get<long long>(v["sequence_number"]), sent.sequence);
  EXPECT_EQ(std::get<long long>(v["sample"]), 17);
  EXPECT_EQ(std::get<double>(v["stamp"]), 1.7);
  EXPECT_EQ(std::get<long long>(v["nq"]), 4);
  EXPECT_EQ(std::get<long long>(v["m"]), 3);
  EXPECT_EQ(std::get<std::vector<double>>(v["q_hat"]), flat(sent.q_hat));
  EXPECT_EQ(std::get<std::vector<double>>(v["qd_hat"]), flat(sent.qd_hat));
  EXPECT_EQ(std::get<std::vector<double>>(v["x_o1"]), flatT(sent.x_O));
  EXPECT_EQ(std::get<std::vector<double>>(v["v_o1"]), flatT(sent.v_O));
  EXPECT_EQ(static_cast<std::uint64_t>(std::get<long long>(v["scenario_digest"])),
            0xfedcba9876543210ull);
  // the fixed part byte by byte: int32 at 0, int64 aligned to 8, int32, double aligned to 8
  const std::vector<std::uint8_t>& b = bytes.front();
  const std::vector<std::uint8_t> head = {0x00, 0x01,              // CDR_LE
                                          b[2], b[3],              // options
                                          0x02, 0x00, 0x00, 0x00,  // sender
                                          0x00, 0x00, 0x00, 0x00,  // padding
                                          0x08, 0x07, 0x06, 0x05, 0x04, 0x03,
                                          0x02, 0x01, 0x11, 0x00, 0x00, 0x00};  // sample 17
  EXPECT_EQ(std::vector<std::uint8_t>(b.begin(), b.begin() + 24), head);
}

TEST(Dds, CapturedStateAndStatusDecodeAgainstTheirRos2Msgs) {
  DdsParticipant p(config(45));
  DdsQos q;
  DdsWriter<MeasuredState> ws(p, "cotrans/state", q);
  DdsReader<MeasuredState> rs(p, "cotrans/state", q);
  DdsWriter<AgentStatus> wa(p, "cotrans/status", q);
  DdsReader<AgentStatus> ra(p, "cotrans/status", q);
  MeasuredState s;
  s.sample = 3;
  s.stamp = 0.3;
  s.x = Eigen::VectorXd::LinSpaced(6, -1.0, 1.5);
  s.u = Eigen::VectorXd::Constant(2, 4.25);
  s.applied = {0, 3};
  s.done = true;
  s.scenario_digest = 42;
  s.x_des = Eigen::VectorXd::LinSpaced(4, 0.5, 2.0);
  s.goal_id = -0x123456789ll;
  ws.write(s);
  AgentStatus a;
  a.sender = 1;
  a.sample = 3;
  a.stamp = 0.3;
  a.u = VecT<double>::Constant(3, -2.5);
  a.u_plan = {VecT<double>::Constant(3, -2.5), VecT<double>::Constant(3, 1.25)};
  a.solve_ms = 2.5;
  a.iterations = 7;
  a.solver_status = "solved";
  a.fallback = "shifted-plan";
  a.holding = true;
  a.stale_predictions = 1;
  a.dropped = 4;
  a.out_of_order_ignored = 2;
  a.rejected = {0, 3, 0, 1};
  a.scenario_digest = 0x8000000000000001ull;
  wa.write(a);
  const auto sb = receiveBytes(rs);
  const auto ab = receiveBytes(ra);
  ASSERT_EQ(sb.size(), 1u);
  ASSERT_EQ(ab.size(), 1u);
  auto vs = CdrDecoder(sb.front()).decode(msgFields("MeasuredState.msg"));
  EXPECT_EQ(std::get<long long>(vs["sample"]), 3);
  EXPECT_EQ(std::get<double>(vs["stamp"]), 0.3);
  EXPECT_EQ(std::get<std::vector<double>>(vs["x"]),
            std::vector<double>(s.x.data(), s.x.data() + 6));
  EXPECT_EQ(std::get<std::vector<double>>(vs["u"]), std::vector<double>(2, 4.25));
  EXPECT_EQ(std::get<std::vector<double>>(vs["applied"]), (std::vector<double>{0, 3}));
  EXPECT_TRUE(std::get<bool>(vs["done"]));
  EXPECT_EQ(static_cast<std::uint64_t>(std::get<long long>(vs["scenario_digest"])), 42u);
  EXPECT_EQ(std::get<std::vector<double>>(vs["x_des"]), (std::vector<double>{0.5, 1.0, 1.5, 2.0}));
  EXPECT_EQ(std::get<long long>(vs["goal_id"]), -0x123456789ll);
  auto va = CdrDecoder(ab.front()).decode(msgFields("AgentStatus.msg"));
  EXPECT_EQ(std::get<long long>(va["sender"]), 1);
  EXPECT_EQ(std::get<std::vector<double>>(va["u"]), std::vector<double>(3, -2.5));
  EXPECT_EQ(std::get<std::vector<double>>(va["u_plan"]),
            (std::vector<double>{-2.5, -2.5, -2.5, 1.25, 1.25, 1.25}));
  EXPECT_EQ(std::get<double>(va["solve_ms"]), 2.5);
  EXPECT_EQ(std::get<long long>(va["iterations"]), 7);
  EXPECT_EQ(std::get<std::string>(va["solver_status"]), "solved");
  EXPECT_EQ(std::get<std::string>(va["fallback"]), "shifted-plan");
  EXPECT_TRUE(std::get<bool>(va["holding"]));
  EXPECT_FALSE(std::get<bool>(va["infeasible"]));
  EXPECT_EQ(std::get<long long>(va["stale_predictions"]), 1);
  EXPECT_EQ(std::get<long long>(va["dropped"]), 4);
  EXPECT_EQ(std::get<long long>(va["out_of_order_ignored"]), 2);
  EXPECT_EQ(std::get<std::vector<double>>(va["rejected"]), (std::vector<double>{0, 3, 0, 1}));
  EXPECT_EQ(static_cast<std::uint64_t>(std::get<long long>(va["scenario_digest"])),
            0x8000000000000001ull);
  EXPECT_EQ(std::get<long long>(vs["scenario_digest"]), 42);
}

TEST(Dds, LivelinessReportsAWriterThatIsGoneAndARestartedOneAsAlive) {
  DdsParticipant p(config(46));
  DdsQos q;
  q.lease_s = 0.2;
  DdsReader<AgentStatus> r(p, "cotrans/status", q);
  AgentStatus a;
  a.sender = 2;
  a.u = VecT<double>::Zero(3);
  auto waitFor = [&](bool dead) {
    const auto t0 = std::chrono::steady_clock::now();
    while (std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() < 5.0) {
      r.take();
      if ((r.notAliveSenders().count(2) > 0) == dead) return true;
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    return false;
  };
  {
    DdsParticipant other(config(46));
    DdsWriter<AgentStatus> w(other, "cotrans/status", q);
    w.write(a);
    ASSERT_EQ(receive(r, 1).size(), 1u);
    EXPECT_TRUE(r.notAliveSenders().empty());
  }
  EXPECT_TRUE(waitFor(true)) << "the writer's end is reported through liveliness";
  EXPECT_GE(r.livelinessLost(), 1);
  DdsParticipant again(config(46));
  DdsWriter<AgentStatus> w2(again, "cotrans/status", q);
  w2.write(a);
  EXPECT_TRUE(waitFor(false)) << "a restarted sender is alive again";
}

TEST(Dds, ConfigKeepsSharedMemoryOffAndNamesTheInterfaceAndPeers) {
  DdsConfig c;
  c.interface = "10.0.0.1";
  c.peers = {"10.0.0.2"};
  const std::string x = ddsConfigXml(c);
  EXPECT_NE(x.find("<SharedMemory><Enable>false</Enable></SharedMemory>"), std::string::npos);
  EXPECT_NE(x.find("address=\"10.0.0.1\""), std::string::npos);
  EXPECT_NE(x.find("<Peer Address=\"10.0.0.2\"/>"), std::string::npos);
  EXPECT_THROW(DdsParticipant(config(-1)), std::invalid_argument);
}

TEST(Dds, ParticipantsOfOneDomainInOneProcessShareItAndOutliveEachOther) {
  DdsQos q;
  auto a = std::make_unique<DdsParticipant>(config(47));
  DdsParticipant b(config(47));
  DdsReader<AgentStatus> r(b, "cotrans/status", q);
  a.reset();  // b's domain stays
  DdsParticipant c(config(47));
  DdsWriter<AgentStatus> w(c, "cotrans/status", q);
  AgentStatus s;
  s.sender = 1;
  s.u = VecT<double>::Zero(3);
  w.write(s);
  EXPECT_EQ(receive(r, 1).size(), 1u);
}

// the shape samplePrediction fits: agent 2 (sender 2) of 4 joints, 3 nodes; the leader m = 3
TeamShape sampleShape() {
  TeamShape s;
  s.digest = 0xfedcba9876543210ull;
  s.m = 3;
  s.nq = {4, 4, 4};
  s.nodes = {3, 3, 3};
  return s;
}

TEST(Dds, ReaderDropsInvalidSamplesAndSamplesOfAnotherWritersSender) {
  DdsQos q;
  DdsParticipant p(config(44));
  DdsParticipant other(config(44));
  // topics of this test only (the domain is shared with other tests)
  DdsWriter<Prediction> w(p, "test/validation/prediction", q);
  DdsWriter<Prediction> forger(other, "test/validation/prediction", q);
  DdsReader<Prediction> r(p, "test/validation/prediction", q);
  r.validateWith(sampleShape(), "test");
  waitMatched(w, r);
  waitMatched(forger, r);
  Prediction leader = samplePrediction();
  leader.sender = 0;
  w.write(leader);
  ASSERT_EQ(receive(r, 1).size(), 1u);
  Prediction f = leader;  // well formed, but sender 0 is w's
  forger.write(f);
  f.q_hat[1](2) = std::nan("");
  forger.write(f);
  f = leader;
  f.q_hat.pop_back();  // another horizon
  f.qd_hat.pop_back();
  f.x_O.pop_back();
  f.v_O.pop_back();
  w.write(f);
  f = leader;
  f.scenario_digest = 1;
  w.write(f);
  w.write(leader);  // still valid after all that
  const auto got = receive(r, 1, 2.0);
  ASSERT_EQ(got.size(), 1u);
  EXPECT_EQ(got[0].q_hat.size(), 3u);
  const RejectCounts& c = r.rejected();
  EXPECT_EQ(c[static_cast<std::size_t>(RejectReason::kWriter)], 1);
  EXPECT_EQ(c[static_cast<std::size_t>(RejectReason::kNonFinite)], 1);
  EXPECT_EQ(c[static_cast<std::size_t>(RejectReason::kSize)], 1);
  EXPECT_EQ(c[static_cast<std::size_t>(RejectReason::kScenarioDigest)], 1);
}

// The team configuration travels with every prediction (docs/transport.md, "Failover"): a
// failover's arrives as sent; one that does not fit the team is dropped and counted
TEST(Dds, ReaderDropsASampleWhoseConfigurationDoesNotFitTheTeam) {
  DdsQos q;
  DdsParticipant p(config(44));
  DdsWriter<Prediction> w(p, "test/validation/configuration", q);
  DdsReader<Prediction> r(p, "test/validation/configuration", q);
  r.validateWith(sampleShape(), "test");
  waitMatched(w, r);
  Prediction lead = samplePrediction();   // agent 3 (sender 2) leads after two deaths and ...
  lead.configuration = {2, {2, 0}, {1}};  // ... a rejoin: epoch 2, 3 > 1, robot 2 passive
  w.write(lead);
  const auto first = receive(r, 1);
  ASSERT_EQ(first.size(), 1u);
  EXPECT_EQ(first[0].configuration.epoch, 2);
  EXPECT_EQ(first[0].configuration.live, (std::vector<int>{2, 0}));
  EXPECT_EQ(first[0].configuration.passive, (std::vector<int>{1}));
  EXPECT_EQ(first[0].x_O.size(), 3u);
  Prediction bad = lead;
  bad.configuration = {2, {2, 0, 1}, {1}};  // agent 2 live and passive
  w.write(bad);
  bad.configuration = {1, {0, 1}, {2}};  // the sender passive in its own configuration
  w.write(bad);
  w.write(lead);
  const auto got = receive(r, 1, 2.0);
  ASSERT_EQ(got.size(), 1u);
  EXPECT_EQ(r.rejected()[static_cast<std::size_t>(RejectReason::kConfiguration)], 2);
  EXPECT_EQ(r.rejected()[static_cast<std::size_t>(RejectReason::kSize)], 0);
}

// fuzz_messages' first finding: a bare encapsulation header passed a null payload to Cyclone's
// normalizer (undefined behaviour, caught by UBSan); it is malformed, for every type
TEST(Dds, DecodeSampleRejectsAHeaderWithoutPayload) {
  const std::vector<std::uint8_t> header = {0, 1, 0, 0};
  const TeamShape shape = sampleShape();
  Prediction p;
  MeasuredState m;
  AgentStatus a;
  Hello h;
  for (const TeamShape* s : {&shape, static_cast<const TeamShape*>(nullptr)}) {
    EXPECT_EQ(decodeSample<Prediction>(header, s, p)->reason, RejectReason::kMalformed);
    EXPECT_EQ(decodeSample<MeasuredState>(header, s, m)->reason, RejectReason::kMalformed);
    EXPECT_EQ(decodeSample<AgentStatus>(header, s, a)->reason, RejectReason::kMalformed);
    EXPECT_EQ(decodeSample<Hello>(header, s, h)->reason, RejectReason::kMalformed);
  }
}

// The message fuzzer's seeds recorded off a real run of the paper team (fuzz/record_corpus.sh)
// are what the wire carries today: each decodes and validates against the paper team's shape.
// A change of a message type makes this fail until the seeds are recorded again.
TEST(Dds, RecordedSeedsDecodeAgainstThePaperTeam) {
  // the recorded run's effective scenario (the script's --duration and --solver) has a digest
  // of its own: the team's Hello announces it, and every sample must carry it
  const Scenario paper = loadScenarioFile(COTRANS_SOURCE_DIR "/scenarios/paper.yaml");
  TeamShape shape = teamShape(paper, scenarioDigest(paper));
  std::vector<std::pair<std::string, std::vector<std::uint8_t>>> seeds;
  for (const auto& e :
       std::filesystem::directory_iterator(COTRANS_SOURCE_DIR "/fuzz/corpus/messages")) {
    const std::string name = e.path().filename().string();
    if (name.rfind("recorded_", 0) != 0) continue;
    std::ifstream f(e.path(), std::ios::binary);
    seeds.emplace_back(name, std::vector<std::uint8_t>((std::istreambuf_iterator<char>(f)),
                                                       std::istreambuf_iterator<char>()));
  }
  bool announced = false;
  for (const auto& [name, data] : seeds) {
    if (data.size() < 5 || (data[0] & 3) != 3) continue;
    Hello h;
    ASSERT_FALSE(
        decodeSample(std::span<const std::uint8_t>(data.data() + 1, data.size() - 1), nullptr, h)
            .has_value())
        << name;
    EXPECT_EQ(h.scenario, "paper") << name;
    if (announced) {
      EXPECT_EQ(h.scenario_digest, shape.digest) << name << ": one team, one digest";
    }
    shape.digest = h.scenario_digest;
    announced = true;
  }
  ASSERT_TRUE(announced) << "no recorded Hello";
  std::map<int, int> decoded;
  for (const auto& [name, data] : seeds) {
    ASSERT_GE(data.size(), 5u) << name;
    ASSERT_EQ(data[0] & 4, 4) << name << ": recorded against the team's shape";
    const int type = data[0] & 3;
    const std::span<const std::uint8_t> bytes(data.data() + 1, data.size() - 1);
    std::optional<Rejection> r;
    Prediction p;
    MeasuredState m;
    AgentStatus a;
    Hello h;
    switch (type) {
      case 0:
        r = decodeSample(bytes, &shape, p);
        break;
      case 1:
        r = decodeSample(bytes, &shape, m);
        break;
      case 2:
        r = decodeSample(bytes, &shape, a);
        break;
      default:
        r = decodeSample(bytes, &shape, h);
        break;
    }
    EXPECT_FALSE(r.has_value()) << name << ": " << (r ? r->detail : "");
    ++decoded[type];
  }
  for (int type = 0; type < 4; ++type)
    EXPECT_GE(decoded[type], 1) << "no recorded seed of message type " << type;
}

TEST(Dds, DecodeSampleReadsTheWireBytesAndRejectsBrokenOnes) {
  DdsQos q;
  DdsParticipant p(config(44));
  DdsWriter<Prediction> w(p, "test/decode/prediction", q);
  DdsReader<Prediction> r(p, "test/decode/prediction", q);
  waitMatched(w, r);
  Prediction sent = samplePrediction();
  sent.sender = 0;
  w.write(sent);
  const auto bytes = receiveBytes(r);
  ASSERT_EQ(bytes.size(), 1u);
  const std::vector<std::uint8_t>& b = bytes.front();
  const TeamShape shape = sampleShape();
  Prediction out;
  EXPECT_FALSE(decodeSample<Prediction>(b, &shape, out));
  EXPECT_EQ(out.q_hat, sent.q_hat);
  EXPECT_EQ(out.v_O, sent.v_O);
  EXPECT_EQ(out.scenario_digest, sent.scenario_digest);
  // every truncation is malformed (or, cut at a field boundary, still caught), never a crash
  for (std::size_t n = 0; n < b.size(); ++n) {
    Prediction o;
    const auto rej = decodeSample<Prediction>(std::span(b.data(), n), &shape, o);
    EXPECT_TRUE(rej.has_value()) << n << " bytes accepted";
  }
  // nq (payload bytes 32..35, after the 4-byte header) = 1000: a size error
  std::vector<std::uint8_t> nq = b;
  nq[36] = 0xe8;
  nq[37] = 0x03;
  const auto r1 = decodeSample<Prediction>(nq, &shape, out);
  ASSERT_TRUE(r1);
  EXPECT_EQ(r1->reason, RejectReason::kSize);
  EXPECT_EQ(r1->field, "nq");
  // the q_hat length (payload bytes 40..43, after m) = 2^31: malformed
  std::vector<std::uint8_t> len = b;
  len[47] = 0x80;
  const auto r2 = decodeSample<Prediction>(len, &shape, out);
  ASSERT_TRUE(r2);
  EXPECT_EQ(r2->reason, RejectReason::kMalformed);
  // another encapsulation
  std::vector<std::uint8_t> enc = b;
  enc[1] = 0x07;
  EXPECT_EQ(decodeSample<Prediction>(enc, &shape, out)->reason, RejectReason::kMalformed);
  // bit flips everywhere: decoded or rejected, never undefined
  for (std::size_t k = 4; k < b.size(); ++k) {
    std::vector<std::uint8_t> flip = b;
    flip[k] ^= 0xa5;
    Prediction o;
    const auto rej = decodeSample<Prediction>(flip, &shape, o);
    if (!rej) {
      EXPECT_EQ(o.q_hat.size(), 3u);
    }
  }
  AgentStatus a;
  Hello h;
  MeasuredState s;
  EXPECT_EQ(decodeSample<AgentStatus>(b, &shape, a).has_value(), true);
  (void)decodeSample<Hello>(b, &shape, h);
  (void)decodeSample<MeasuredState>(b, &shape, s);
}

// --ros2: the participant's configuration is exactly the shipped file, and Cyclone takes it
TEST(Dds, Ros2ConfigIsExactlyTheShippedFile) {
  std::ifstream f(COTRANS_SOURCE_DIR "/config/cyclonedds-ros2.xml", std::ios::binary);
  ASSERT_TRUE(f) << "config/cyclonedds-ros2.xml";
  const std::string shipped((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  DdsConfig c = config(50);
  c.ros2 = true;
  c.interface = "10.0.0.1";  // (ignored with ros2)
  EXPECT_EQ(ddsConfigXml(c), shipped);
  EXPECT_NE(shipped.find("<SharedMemory>"), std::string::npos);
  DdsParticipant p(c);
  DdsWriter<Goal> w(p, "test/ros2/goal", ros2DefaultQos());
  DdsReader<Goal> r(p, "test/ros2/goal", ros2DefaultQos());
  waitMatched(w, r);
  w.write(Goal{7, {1.0, 2.0}});
  const std::vector<Goal> got = receive(r, 1);
  ASSERT_EQ(got.size(), 1u);
  EXPECT_EQ(got.front().id, 7);
  EXPECT_EQ(got.front().x_des, (std::vector<double>{1.0, 2.0}));
}

// a default ROS 2 subscriber (RELIABLE, VOLATILE, KEEP_LAST 10, no deadline, infinite lease)
// matches the team's writers (TRANSIENT_LOCAL, a deadline, a 0.5 s lease), and the plant's goal
// reader (ROS 2's default QoS) matches a default ROS 2 publisher; the goal decodes from the wire
TEST(Dds, Ros2DefaultQosMatchesTheTeamsWritersAndTheGoalReader) {
  // two participants (a topic's QoS is one per participant): the team's and the ROS 2 node's
  DdsParticipant p(config(50)), node(config(50));
  DdsQos team;
  team.deadline_s = 1.0;
  DdsWriter<MeasuredState> ws(p, "test/ros2/state", team);
  DdsReader<MeasuredState> rs(node, "test/ros2/state", ros2DefaultQos());
  waitMatched(ws, rs);
  EXPECT_EQ(ws.matchedReaders(), 1);
  DdsQos publisher = ros2DefaultQos();
  publisher.xcdr2_too = false;
  DdsWriter<Goal> wg(node, "test/ros2/goal2", publisher);
  DdsReader<Goal> rg(p, "test/ros2/goal2", ros2DefaultQos());
  waitMatched(wg, rg);
  EXPECT_EQ(rg.matchedWriters(), 1);
  wg.write(Goal{3, {4.0, -2.0, 0.9, 1.5}});
  const auto bytes = receiveBytes(rg);
  ASSERT_EQ(bytes.size(), 1u);
  auto v = CdrDecoder(bytes.front()).decode(msgFields("Goal.msg"));
  EXPECT_EQ(std::get<long long>(v["id"]), 3);
  EXPECT_EQ(std::get<std::vector<double>>(v["x_des"]), (std::vector<double>{4.0, -2.0, 0.9, 1.5}));
  TeamShape shape = sampleShape();
  shape.m = 4;
  Goal g;
  EXPECT_FALSE(decodeSample<Goal>(bytes.front(), &shape, g));
  EXPECT_EQ(g.x_des.size(), 4u);
  // more values than any task has: a size error on the wire (the rest is checkGoal's)
  wg.write(Goal{5, std::vector<double>(7, 1.0)});
  const auto big = receiveBytes(rg);
  ASSERT_EQ(big.size(), 1u);
  const auto r = decodeSample<Goal>(big.front(), &shape, g);
  ASSERT_TRUE(r.has_value());
  EXPECT_EQ(r->reason, RejectReason::kSize);
}

}  // namespace
}  // namespace cotrans
