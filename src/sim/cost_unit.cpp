#include "cotrans/sim/cost_unit.hpp"

#include <algorithm>
#include <chrono>
#include <ctime>
#include <fstream>
#include <thread>

#include "cotrans/model/robot_algorithms.hpp"

namespace cotrans {

double clockSeconds(EvaluationCostSettings::Clock clock) {
  if (clock == EvaluationCostSettings::Clock::kThreadCpu) {
    timespec ts{};
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
    return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
  }
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

double agentTermsEvaluationSeconds(const RobotModel& robot, const VecJ<double>& q,
                                   const VecJ<double>& qd, const EvaluationCostSettings& s) {
  RobotData d(robot);
  volatile double sink = 0.0;  // every evaluation's result is read: none is optimized away
  auto evaluate = [&](long count) {
    for (long k = 0; k < count; ++k) {
      computeAgentTerms(robot, d, q, qd);
      sink = sink + d.M(0, 0);
    }
  };
  auto now = [&] { return clockSeconds(s.clock); };
  // warm-up, and the batch size: doubled until a batch lasts batch_s
  long count = 1;
  const double w0 = now();
  while (now() - w0 < s.warmup_s) evaluate(1);
  for (;;) {
    const double t0 = now();
    evaluate(count);
    if (now() - t0 >= s.batch_s || count >= (1L << 24)) break;
    count *= 2;
  }
  std::vector<double> per(static_cast<std::size_t>(std::max(1, s.batches)));
  for (double& v : per) {
    const double t0 = now();
    evaluate(count);
    v = (now() - t0) / static_cast<double>(count);
  }
  std::nth_element(per.begin(), per.begin() + static_cast<long>(per.size() / 2), per.end());
  return per[per.size() / 2];
}

std::vector<double> agentEvaluationSeconds(const Scenario& sc, const EvaluationCostSettings& s) {
  const TeamModel& team = sc.team();
  std::vector<double> out;
  for (int i = 0; i < team.agents(); ++i) {
    const RobotModel& r = team.robots[static_cast<std::size_t>(i)];
    const VecJ<double> qd = VecJ<double>::Constant(r.nq(), 0.1);
    out.push_back(agentTermsEvaluationSeconds(r, sc.q0()[static_cast<std::size_t>(i)], qd, s));
  }
  return out;
}

MachineInfo machineInfo() {
  MachineInfo m;
  std::ifstream f("/proc/cpuinfo");
  std::string line;
  while (std::getline(f, line)) {
    if (line.rfind("model name", 0) != 0) continue;
    const std::size_t c = line.find(':');
    if (c == std::string::npos) continue;
    std::string v = line.substr(c + 1);
    v.erase(0, v.find_first_not_of(" \t"));
    if (!v.empty()) m.cpu = v;
    break;
  }
  m.cores = static_cast<int>(std::thread::hardware_concurrency());
  return m;
}

}  // namespace cotrans
