#include "scaling_command.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <limits>
#include <map>
#include <set>
#include <sstream>
#include <stdexcept>

#include <fmt/core.h>
#include <nlohmann/json.hpp>

#include "cotrans/io/files.hpp"
#include "cotrans/io/results.hpp"
#include "cotrans/io/scenario_generator.hpp"
#include "cotrans/io/scenario_yaml.hpp"
#include "cotrans/problem/limits.hpp"
#include "cotrans/sim/closed_loop.hpp"
#include "cotrans/sim/cost_unit.hpp"
#include "cotrans/solver/solver_factory.hpp"
#include "plot_scaling_script.hpp"
#include "run_command.hpp"

namespace cotrans::app {

namespace fs = std::filesystem;
using Json = nlohmann::json;

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

void checkOptions(const ScalingOptions& o) {
  if (o.sizes.empty()) throw std::invalid_argument("--sizes: at least one team size expected");
  std::set<int> seen;
  for (int n : o.sizes) {
    if (n < kMinAgents || n > kMaxAgents)
      throw std::invalid_argument("--sizes: team sizes " + std::to_string(kMinAgents) + " to " +
                                  std::to_string(kMaxAgents) + " expected, got " +
                                  std::to_string(n));
    if (!seen.insert(n).second)
      throw std::invalid_argument("--sizes: " + std::to_string(n) + " given twice");
  }
  if (o.controllers.empty())
    throw std::invalid_argument("--controllers: decentralized, centralized or both expected");
  for (const std::string& c : o.controllers)
    if (c != "decentralized" && c != "centralized")
      throw std::invalid_argument("--controllers: decentralized or centralized expected, got '" +
                                  c + "'");
  const std::vector<std::string> solvers = availableSolvers();
  if (std::find(solvers.begin(), solvers.end(), o.solver) == solvers.end())
    throw std::invalid_argument("--solver: unknown solver '" + o.solver + "'");
  if (!(std::isfinite(o.duration) && o.duration >= 0.1 && o.duration <= kMaxDuration))
    throw std::invalid_argument("--duration: a value in [0.1, " +
                                fmt::format("{:g}", kMaxDuration) + "] s expected");
}

// one run's row of scaling.csv (and entry of scaling.json)
struct Row {
  int agents = 0;
  std::string controller;
  int samples = 0;
  bool converged = false, held = false;
  double t_converge = kNaN, wall = 0.0, solve_total = 0.0, unit_us = kNaN;
  double solve_p50 = 0.0, solve_p99 = 0.0, leader_p50 = kNaN, follower_p50 = kNaN;
  double prefetch_p50 = 0.0, team_p50 = 0.0, team_p99 = 0.0;
  double messages = 0.0, bytes = 0.0;
  double agent_clearance = kNaN, singularity = kNaN, arm_speed = kNaN;
  int fallbacks = 0, failures = 0, violations = 0;
  double evals(double ms) const { return std::isfinite(unit_us) ? 1e3 * ms / unit_us : kNaN; }
};

Row rowOf(int n, const Scenario& sc, const RunResult& r) {
  Row w;
  w.agents = n;
  w.controller = r.controller;
  w.samples = r.agents.empty() ? 0 : static_cast<int>(r.agents.front().solve_ms.size());
  w.converged = r.converged;
  w.held = r.constraints.allHeld();
  w.violations = static_cast<int>(r.constraints.violations.size());
  w.t_converge = r.converged ? r.time_to_converge_s : kNaN;
  w.wall = r.wall_time_s;
  std::vector<double> all, leader, followers, prefetch, per_sample(w.samples, 0.0);
  double unit = 0.0;
  for (std::size_t i = 0; i < r.agents.size(); ++i) {
    const AgentRunStats& a = r.agents[i];
    unit += a.model_evaluation_s / static_cast<double>(r.agents.size());
    for (std::size_t k = 0; k < a.solve_ms.size(); ++k) {
      all.push_back(a.solve_ms[k]);
      (i == 0 ? leader : followers).push_back(a.solve_ms[k]);
      if (k < per_sample.size()) per_sample[k] += a.solve_ms[k];
      w.solve_total += 1e-3 * a.solve_ms[k];
    }
    for (double v : a.prefetch_ms)
      if (v > 0.0) prefetch.push_back(v);
    w.fallbacks += a.fallbacks;
    w.failures += a.failures;
  }
  w.unit_us = unit > 0.0 ? 1e6 * unit : kNaN;
  w.solve_p50 = percentile(all, 0.5);
  w.solve_p99 = percentile(all, 0.99);
  if (r.controller == "decentralized") {
    w.leader_p50 = percentile(leader, 0.5);
    w.follower_p50 = followers.empty() ? kNaN : percentile(followers, 0.5);
  }
  w.prefetch_p50 = percentile(prefetch, 0.5);
  w.team_p50 = percentile(per_sample, 0.5);
  w.team_p99 = percentile(per_sample, 0.99);
  if (w.samples > 0) {
    w.messages = static_cast<double>(r.transport.predictions_sent) / w.samples;
    w.bytes = static_cast<double>(r.transport.prediction_bytes) / w.samples;
  }
  // an extremum with nothing to measure is missing (NaN: an empty cell, null), never its sentinel
  const MeasuredExtrema me = measuredExtrema(sc, r);
  w.agent_clearance = me.agent_pair ? r.min_inter_agent_clearance_m : kNaN;
  w.singularity = me.any ? r.min_singularity_margin : kNaN;
  w.arm_speed = me.arm_speed ? r.min_arm_speed_margin : kNaN;
  return w;
}

std::string csvNumber(double v) {
  return std::isfinite(v) ? fmt::format("{:.6g}", v) : std::string();
}

const char* const kCsvHeader =
    "agents,controller,solver,samples,converged,time_to_converge_s,constraints_held,violations,"
    "wall_time_s,solve_total_s,plant_and_loop_s,model_evaluation_us,solve_p50_ms,solve_p99_ms,"
    "solve_p50_evaluations,solve_p99_evaluations,leader_solve_p50_ms,follower_solve_p50_ms,"
    "prefetch_p50_ms,team_compute_p50_ms,team_compute_p99_ms,team_compute_p50_evaluations,"
    "prediction_messages_per_sample,prediction_bytes_per_sample,min_inter_agent_clearance_m,"
    "min_singularity_margin,min_arm_speed_margin,fallbacks,failures\n";

std::string csvRow(const Row& w, const std::string& solver) {
  std::ostringstream o;
  o << w.agents << ',' << w.controller << ',' << solver << ',' << w.samples << ','
    << (w.converged ? 1 : 0) << ',' << csvNumber(w.t_converge) << ',' << (w.held ? 1 : 0) << ','
    << w.violations << ',' << csvNumber(w.wall) << ',' << csvNumber(w.solve_total) << ','
    << csvNumber(w.wall - w.solve_total) << ',' << csvNumber(w.unit_us) << ','
    << csvNumber(w.solve_p50) << ',' << csvNumber(w.solve_p99) << ','
    << csvNumber(w.evals(w.solve_p50)) << ',' << csvNumber(w.evals(w.solve_p99)) << ','
    << csvNumber(w.leader_p50) << ',' << csvNumber(w.follower_p50) << ','
    << csvNumber(w.prefetch_p50) << ',' << csvNumber(w.team_p50) << ',' << csvNumber(w.team_p99)
    << ',' << csvNumber(w.evals(w.team_p50)) << ',' << csvNumber(w.messages) << ','
    << csvNumber(w.bytes) << ',' << csvNumber(w.agent_clearance) << ',' << csvNumber(w.singularity)
    << ',' << csvNumber(w.arm_speed) << ',' << w.fallbacks << ',' << w.failures << '\n';
  return o.str();
}

Json number(double v) {
  return std::isfinite(v) ? Json(v) : Json(nullptr);
}

Json rowJson(const Row& w) {
  return {{"agents", w.agents},
          {"controller", w.controller},
          {"samples", w.samples},
          {"converged", w.converged},
          {"time_to_converge_s", number(w.t_converge)},
          {"constraints_held", w.held},
          {"violations", w.violations},
          {"wall_time_s", w.wall},
          {"solve_total_s", w.solve_total},
          {"plant_and_loop_s", w.wall - w.solve_total},
          {"model_evaluation_us", number(w.unit_us)},
          {"solve_ms", {{"p50", w.solve_p50}, {"p99", w.solve_p99}}},
          {"solve_evaluations",
           {{"p50", number(w.evals(w.solve_p50))}, {"p99", number(w.evals(w.solve_p99))}}},
          {"leader_solve_p50_ms", number(w.leader_p50)},
          {"follower_solve_p50_ms", number(w.follower_p50)},
          {"prefetch_p50_ms", w.prefetch_p50},
          {"team_compute_per_sample_ms", {{"p50", w.team_p50}, {"p99", w.team_p99}}},
          {"team_compute_per_sample_evaluations_p50", number(w.evals(w.team_p50))},
          {"prediction_messages_per_sample", w.messages},
          {"prediction_bytes_per_sample", w.bytes},
          {"min_inter_agent_clearance_m", number(w.agent_clearance)},
          {"min_singularity_margin", number(w.singularity)},
          {"min_arm_speed_margin", number(w.arm_speed)},
          {"fallbacks", w.fallbacks},
          {"failures", w.failures}};
}

void printRow(const Row& w) {
  fmt::print(
      "N = {:2d} {:<13} solve p50 {:8.3f} ms ({:7.0f} evaluations), team compute per sample "
      "p50 {:8.2f} ms, {:5.1f} predictions / {:7.0f} B per sample, {}{}\n",
      w.agents, w.controller, w.solve_p50, w.evals(w.solve_p50), w.team_p50, w.messages, w.bytes,
      w.converged ? fmt::format("converged at {:.1f} s", w.t_converge) : "not converged",
      w.held ? "" : fmt::format(", {} constraint(s) VIOLATED", w.violations));
}

}  // namespace

int runScaling(const ScalingOptions& o) {
  checkOptions(o);
  const fs::path dir = o.out.empty() ? fs::path("out") / "scaling-bench" : fs::path(o.out);
  const bool is_default = o.out.empty();
  prepareOutputDir(dir, o.overwrite || is_default, is_default ? "output directory" : "--out");
  const MachineInfo machine = machineInfo();
  std::ostringstream sizes;
  for (std::size_t k = 0; k < o.sizes.size(); ++k) sizes << (k > 0 ? "," : "") << o.sizes[k];
  if (!o.quiet)
    fmt::print("scaling study on {} ({} cores): sizes {}, {} s each, solver {}\n", machine.cpu,
               machine.cores, sizes.str(), o.duration, o.solver);
  std::string csv = kCsvHeader;
  Json runs = Json::array();
  bool all_held = true, all_converged = true;
  for (int n : o.sizes) {
    const Scenario sc = buildScenario(scalingScenario(n, o.duration), "scaling team");
    for (const std::string& c : o.controllers) {
      ClosedLoopOptions opt;
      opt.solver = o.solver;
      const RunResult r = runClosedLoop(
          sc, c == "centralized" ? ControllerKind::kCentralized : ControllerKind::kDecentralized,
          opt);
      const Row w = rowOf(n, sc, r);
      csv += csvRow(w, o.solver);
      runs.push_back(rowJson(w));
      all_held = all_held && w.held;
      all_converged = all_converged && w.converged;
      printRow(w);
    }
  }
  Json j = {{"machine", {{"cpu", machine.cpu}, {"cores", machine.cores}}},
            {"solver", o.solver},
            {"duration_s", o.duration},
            {"sizes", o.sizes},
            {"note",
             "generated teams (scalingScenario, docs/scaling.md), each controller run in this "
             "process one after the other; solve times per agent and per sample, also in model "
             "evaluations (one computeAgentTerms in doubles, measured in this process); "
             "predictions: what the agents send each other per sample, in bytes on a DDS wire "
             "(CDR); plant_and_loop_s: wall time outside the solves (plant, constraint checks)"},
            {"runs", runs}};
  std::vector<std::string> written;
  writeFileAtomic(dir / "scaling.csv", csv);
  written.push_back((dir / "scaling.csv").string());
  writeFileAtomic(dir / "scaling.json",
                  j.dump(2, ' ', false, Json::error_handler_t::replace) + "\n");
  written.push_back((dir / "scaling.json").string());
  std::vector<std::string> figures;
  if (o.plots) figures = runPlotScript(dir, "plot_scaling.py", kPlotScalingScript, written);
  for (const std::string& f : written) fmt::print("wrote {}\n", f);
  for (const std::string& f : figures) fmt::print("wrote {}\n", f);
  if (!all_held) return kExitConstraintViolated;
  return all_converged ? kExitConverged : kExitNotConverged;
}

}  // namespace cotrans::app
