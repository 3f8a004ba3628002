// Round trip of one message over the DDS layer (comm/dds.hpp) on loopback: a Prediction of the
// paper's size (N = 5, 4 joints, the leader's x_O1 and v_O1) sent by one participant, echoed by
// a second one on its own thread, received by the first. Half of it is the one-way latency
// docs/transport.md reports. Discovery (the participants find each other) is outside the timing.
#include <benchmark/benchmark.h>

#include <atomic>
#include <chrono>
#include <thread>

#include "cotrans/comm/dds.hpp"

namespace {

cotrans::Prediction paperSizedPrediction() {
  cotrans::Prediction p;
  p.sender = 0;
  for (int k = 0; k <= 5; ++k) {
    p.q_hat.push_back(cotrans::VecJ<double>::Constant(4, 0.1 * k));
    p.qd_hat.push_back(cotrans::VecJ<double>::Constant(4, 0.2));
    p.x_O.push_back(cotrans::VecT<double>::Constant(4, 1.0));
    p.v_O.push_back(cotrans::VecT<double>::Constant(4, 0.5));
  }
  return p;
}

void DdsPredictionRoundTrip(benchmark::State& state) {
  cotrans::DdsConfig c;
  c.domain = 60;
  cotrans::DdsQos q;
  q.transient_local = false;
  cotrans::DdsParticipant a(c), b(c);
  cotrans::DdsWriter<cotrans::Prediction> ping(a, "bench/ping", q);
  cotrans::DdsReader<cotrans::Prediction> pong_in(a, "bench/pong", q);
  cotrans::DdsReader<cotrans::Prediction> ping_in(b, "bench/ping", q);
  cotrans::DdsWriter<cotrans::Prediction> pong(b, "bench/pong", q);
  while (ping.matchedReaders() < 1 || pong.matchedReaders() < 1)
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  std::atomic<bool> stop{false};
  std::thread echo([&] {
    while (!stop) {
      if (!ping_in.waitForData(0.01)) continue;
      for (const cotrans::Prediction& p : ping_in.take()) pong.write(p);
    }
  });
  cotrans::Prediction p = paperSizedPrediction();
  for (auto _ : state) {
    ++p.sequence;
    ping.write(p);
    for (bool got = false; !got;) {
      pong_in.waitForData(1.0);
      got = !pong_in.take().empty();
    }
  }
  stop = true;
  echo.join();
}
BENCHMARK(DdsPredictionRoundTrip)->Unit(benchmark::kMicrosecond)->UseRealTime();

}  // namespace
