// The benchmarks' machine-independent counter (issue 20; sim/cost_unit.hpp): the thread CPU time
// of one iteration of the timed loop divided by one computeAgentTerms of the benchmark's robot in
// doubles, in thread CPU time too, measured once per process and robot with the library's own
// agentTermsEvaluationSeconds (the unit summary.json uses, there on wall time). CPU time on both
// sides, so that other load on the machine moves neither. Counter "evaluations"; "unit_ns" is
// the unit itself. For benchmarks whose work runs on this thread only (the model's).
#pragma once

#include <map>
#include <mutex>
#include <string>
#include <utility>

#include <benchmark/benchmark.h>

#include "cotrans/model/robot.hpp"
#include "cotrans/sim/cost_unit.hpp"

namespace cotrans {

/// One computeAgentTerms of `robot` at a fixed mid-range state, s, on `clock` (cached by robot
/// name and clock).
inline double evaluationUnit(
    const RobotModel& robot,
    EvaluationCostSettings::Clock clock = EvaluationCostSettings::Clock::kThreadCpu) {
  static std::mutex mutex;
  static std::map<std::pair<std::string, int>, double> cache;
  const std::lock_guard<std::mutex> lock(mutex);
  const std::pair<std::string, int> key{robot.name, static_cast<int>(clock)};
  auto it = cache.find(key);
  if (it != cache.end()) return it->second;
  const VecJ<double> q = VecJ<double>::Constant(robot.nq(), 0.3);
  const VecJ<double> qd = VecJ<double>::Constant(robot.nq(), 0.1);
  EvaluationCostSettings s;
  s.batches = 15;
  s.clock = clock;
  return cache[key] = agentTermsEvaluationSeconds(robot, q, qd, s);
}

/// Constructed just before the timed loop, destroyed after it: sets st.counters["evaluations"]
/// to the loop's wall time per iteration in units of evaluationUnit(robot).
class InEvaluations {
 public:
  InEvaluations(benchmark::State& st, const RobotModel& robot)
      : st_(st), unit_(evaluationUnit(robot)), t0_(cpuNow()) {}
  InEvaluations(const InEvaluations&) = delete;
  InEvaluations& operator=(const InEvaluations&) = delete;
  ~InEvaluations() {
    const double s = cpuNow() - t0_;
    const auto n = static_cast<double>(st_.iterations());
    if (n > 0 && unit_ > 0.0) st_.counters["evaluations"] = s / n / unit_;
    st_.counters["unit_ns"] = 1e9 * unit_;
  }

 private:
  static double cpuNow() { return clockSeconds(EvaluationCostSettings::Clock::kThreadCpu); }
  benchmark::State& st_;
  double unit_;
  double t0_;
};

}  // namespace cotrans
