// Records the samples a running cotrans DDS team publishes, as the wire carries them, into seed
// files of the message fuzzer (fuzz/fuzz_messages.cpp): each file is one type byte (0
// Prediction, 1 MeasuredState, 2 AgentStatus, 3 Hello; +4: decoded against the paper team's
// shape), then the serialized sample (4-byte encapsulation header, XCDR1 payload) exactly as
// DdsReader::takeSerialized returns it. The seeds of fuzz/corpus/messages/recorded_* come from
// this tool during a real run (fuzz/record_corpus.sh), so the fuzzer mutates real messages.
//
// Usage: record_samples DOMAIN OUT_DIR [PER_TYPE] [WAIT_S]. Keeps the first PER_TYPE (default 4)
// samples of each type, spread over the run (one of every 10; every Hello). Exit 0 when every
// type was recorded PER_TYPE times within WAIT_S seconds (default 120), 1 if not, 2 on an error.
#include <array>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <fstream>
#include <string>
#include <vector>

#include "cotrans/comm/dds.hpp"

namespace {

using Clock = std::chrono::steady_clock;

struct Recorder {
  std::string dir;
  int per_type = 4;
  std::array<int, 4> seen{}, kept{};
  static constexpr std::array<const char*, 4> kNames = {"prediction", "state", "status", "hello"};

  void keep(int type, const std::vector<std::uint8_t>& bytes) {
    const auto t = static_cast<std::size_t>(type);
    const int n = seen[t]++;
    const int stride = type == 3 ? 1 : 10;  // each process announces itself once
    if (kept[t] >= per_type || n % stride != 0) return;
    const std::string path =
        dir + "/recorded_" + kNames[t] + "_" + std::to_string(kept[t]) + ".bin";
    std::ofstream f(path, std::ios::binary | std::ios::trunc);
    // shaped (type + 4): the paper team's shape, which the recorded run uses
    const char head = static_cast<char>(type + 4);
    f.write(&head, 1);
    f.write(reinterpret_cast<const char*>(bytes.data()),
            static_cast<std::streamsize>(bytes.size()));
    if (!f) throw std::runtime_error("cannot write " + path);
    ++kept[t];
  }
  bool done() const {
    for (int k : kept)
      if (k < per_type) return false;
    return true;
  }
};

template <class T>
void drain(cotrans::DdsReader<T>& r, int type, Recorder& rec) {
  for (const std::vector<std::uint8_t>& b : r.takeSerialized()) rec.keep(type, b);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 3) {
    std::fprintf(stderr, "usage: record_samples DOMAIN OUT_DIR [PER_TYPE] [WAIT_S]\n");
    return 2;
  }
  try {
    cotrans::DdsConfig cfg;
    cfg.domain = std::stoi(argv[1]);
    Recorder rec;
    rec.dir = argv[2];
    if (argc > 3) rec.per_type = std::stoi(argv[3]);
    const double wait_s = argc > 4 ? std::stod(argv[4]) : 120.0;
    cotrans::DdsParticipant p(cfg);
    cotrans::DdsQos qos;  // the team's (docs/transport.md, "QoS"): reliable, transient local
    cotrans::DdsReader<cotrans::Prediction> pred(p, "cotrans/prediction", qos);
    cotrans::DdsReader<cotrans::MeasuredState> state(p, "cotrans/state", qos);
    cotrans::DdsReader<cotrans::AgentStatus> status(p, "cotrans/status", qos);
    cotrans::DdsReader<cotrans::Hello> hello(p, "cotrans/hello", qos);
    const auto end = Clock::now() + std::chrono::duration<double>(wait_s);
    while (!rec.done() && Clock::now() < end) {
      state.waitForData(0.05);
      drain(pred, 0, rec);
      drain(state, 1, rec);
      drain(status, 2, rec);
      drain(hello, 3, rec);
    }
    for (std::size_t t = 0; t < 4; ++t)
      std::printf("record_samples: %s: %d seen, %d kept\n", Recorder::kNames[t], rec.seen[t],
                  rec.kept[t]);
    return rec.done() ? 0 : 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "record_samples: %s\n", e.what());
    return 2;
  }
}
