#include "run_command.hpp"

#include <unistd.h>
#include <algorithm>
#include <cstdio>

#include <fmt/core.h>

#include "cotrans/sim/closed_loop.hpp"

namespace cotrans::app {

namespace {
double percentile(std::vector<double> v, double p) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const auto k = static_cast<std::size_t>(
      std::clamp(p * static_cast<double>(v.size() - 1), 0.0, static_cast<double>(v.size() - 1)));
  return v[k];
}
}  // namespace

int runScenario(const Scenario& sc) {
  ClosedLoopOptions opt;
  const bool tty = isatty(fileno(stderr)) != 0;
  opt.progress = [tty](double p) {
    if (!tty) return;
    const int w = 40;
    const int f = static_cast<int>(p * w);
    std::fprintf(stderr, "\r[%s%s] %3.0f%%", std::string(static_cast<std::size_t>(f), '#').c_str(),
                 std::string(static_cast<std::size_t>(w - f), ' ').c_str(), 100 * p);
    if (p >= 1.0) std::fprintf(stderr, "\n");
  };
  const RunResult r = runDecentralized(sc, opt);
  const TrajectorySample& last = r.samples.back();
  fmt::print("scenario {}  controller {}  solver {}  steps {}  sim {:.1f} s  wall {:.2f} s\n",
             sc.name, r.controller, r.solver, r.steps, r.sim_time_s, r.wall_time_s);
  fmt::print("final x_O = [{:.4f} {:.4f} {:.4f} {:.4f}]  |e| = {:.3e}\n", last.x_O(0), last.x_O(1),
             last.x_O(2), last.x_O(3), last.e[0].head(4).norm());
  fmt::print(
      "converged {} at {:.1f} s; min obstacle sigma {:.4f}; min agent sigma {:.4f}; min "
      "singularity margin {:.4f}; min arm-speed margin {:.4f}; max |u| {:.3f}; max c(x_O) {:.4f}; "
      "grasp {:.2e}\n",
      r.converged, r.time_to_converge_s, r.min_obstacle_separation, r.min_agent_separation,
      r.min_singularity_margin, r.min_arm_speed_margin, r.max_abs_input, r.max_obstacle_function,
      r.max_grasp_inconsistency);
  for (std::size_t i = 0; i < r.agents.size(); ++i) {
    const AgentRunStats& a = r.agents[i];
    fmt::print(
        "agent {}: solve ms p50 {:.1f} p99 {:.1f} max {:.1f}; failures {} infeasible {} "
        "tracking residual {:.2e}\n",
        i + 1, percentile(a.solve_ms, 0.5), percentile(a.solve_ms, 0.99),
        percentile(a.solve_ms, 1.0), a.failures, a.infeasible, a.max_tracking_residual);
  }
  if (r.plant_failed) fmt::print("plant failed: {}\n", r.plant_error);
  return r.converged ? 0 : 1;
}

}  // namespace cotrans::app
