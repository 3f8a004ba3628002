// Per-solve cost of the NMPC problems under each NLP solver (Ipopt, full SQP, real-time SQP) on
// real instances, and the cost of whole closed-loop runs.
//
// Instances are captured from the closed loop itself: runDecentralized / runCentralized run with
// a make_solver factory whose solver forwards to Ipopt and, at a fixed set of sampling instants,
// copies the OCP's input() (everything that changes per solve), its terminal weight and the
// start point the controller passed. A benchmark rebuilds the OCP from the scenario (as the
// closed loop does), sets the terminal weight and the captured input, and times solve() from
// the captured start, cycling over the captured instants (kInstants instants over the first
// 12 s of the paper run), so that the median covers several states.
//
// Families (filter with --benchmark_filter):
//   BM_Solve/<problem>/<solver>        problem: leader, follower (agent 2), central
//   BM_SolveRatio/<problem>            the three solvers back to back on each instant: paired
//                                      speedups speedup_sqp, speedup_rti, speedup_rti_feedback
//   BM_Horizon/<solver>/N:<N>          the leader's problem for N = 5, 10, 20, 40
//   BM_Agents/<kind>/<solver>/agents:<n> per-sample compute for 2, 3, 4 agents
//   BM_WholeRun/<kind>/<solver>        the whole 60 s paper run (slow: Iterations(1))
//   BM_WholeRunPrefetch                 decentralized sqp-rti with and without the background
//                                       preparation, alternately: medians and their ratio
// Counters (times in microseconds unless named _ms / _s): median_us and p99_us of the per-solve
// (or per-sample) wall time over every timed iteration, cpu_median_us / cpu_p99_us the same in
// process CPU time (less sensitive to other load on the machine); for sqp-rti also prep_* and
// feedback_* (the two phases, over the calls that took the real-time path) and rti_full_solves
// (calls that ran the full SQP: not ready, or rescue of an unusable iterate); speedup_vs_ipopt =
// Ipopt's median measured earlier in the same process on the same instants / this median; status
// counts st_<status> and unusable (usableSolve false: the closed loop would fall back);
// median_evals, p99_evals, prep_median_evals, feedback_median_evals: the same in model
// evaluations (one computeAgentTerms of the paper's robot in doubles, in_evaluations.hpp).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <map>
#include <memory>
#include <mutex>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

#include <benchmark/benchmark.h>

#include "cotrans/agent/fallback.hpp"
#include "cotrans/io/scenario_yaml.hpp"
#include "cotrans/ocp/agent_ocp.hpp"
#include "cotrans/ocp/centralized_ocp.hpp"
#include "cotrans/sim/closed_loop.hpp"
#include "cotrans/sim/scenario.hpp"
#include "cotrans/solver/ipopt_solver.hpp"
#include "cotrans/solver/sqp_solver.hpp"
#include "in_evaluations.hpp"

#ifndef COTRANS_SCENARIO_DIR
#define COTRANS_SCENARIO_DIR "scenarios"
#endif

namespace cotrans {
namespace {

using Clock = std::chrono::steady_clock;

// sampling instants captured: kFirst, kFirst + kStride, ... (h = 0.1 s: 0.5 s .. 11.3 s)
constexpr int kInstants = 10;
constexpr int kFirst = 5;
constexpr int kStride = 12;

int instantSample(int c) {
  return kFirst + c * kStride;
}

// ---------------------------------------------------------------------------------------------
// capture

struct AgentInstance {
  int sample = 0;
  AgentOcpInput input;
  NlpPoint start;
  Eigen::MatrixXd P;  ///< terminal weight of the closed loop's OCP
  double ref_objective = 0.0;
  std::string ref_status;
};

struct CentralInstance {
  int sample = 0;
  CentralizedOcpInput input;
  NlpPoint start;
  Eigen::MatrixXd P;
  double ref_objective = 0.0;
  std::string ref_status;
};

struct Capture {
  Scenario sc;
  /// agents[i]: instances of agent i (decentralized) by sample index, at s - 1 and s for every
  /// captured instant s (s - 1: the warm start of the horizon variants)
  std::vector<std::map<int, AgentInstance>> agents;
  std::map<int, CentralInstance> central;
  double capture_wall_s = 0.0;
};

std::set<int> capturedSamples() {
  std::set<int> s;
  for (int c = 0; c < kInstants; ++c) {
    s.insert(instantSample(c));
    s.insert(instantSample(c) - 1);
  }
  return s;
}

// Forwards to Ipopt; copies the problem at the captured sampling instants (one solve per
// sampling instant per controller, so the call count is the sample index).
class CapturingSolver final : public NlpSolver {
 public:
  CapturingSolver(const NlpSolverSettings& s, std::map<int, AgentInstance>* agent_sink,
                  std::map<int, CentralInstance>* central_sink)
      : ipopt_(s),
        samples_(capturedSamples()),
        agent_sink_(agent_sink),
        central_sink_(central_sink) {}
  std::string name() const override { return "ipopt"; }
  NlpSolveResult solve(Nlp& nlp, const NlpPoint& start) override {
    const int j = count_++;
    const bool take = samples_.count(j) > 0;
    AgentInstance ai;
    CentralInstance ci;
    if (take) {
      if (auto* a = dynamic_cast<AgentOcp*>(&nlp)) {
        ai.sample = j;
        ai.input = a->input();
        ai.start = start;
        ai.P = a->terminalWeight();
      } else if (auto* c = dynamic_cast<CentralizedOcp*>(&nlp)) {
        ci.sample = j;
        ci.input = c->input();
        ci.start = start;
        ci.P = c->terminalWeight();
      } else {
        throw std::logic_error("capture: unknown Nlp type");
      }
    }
    NlpSolveResult r = ipopt_.solve(nlp, start);
    if (take) {
      if (agent_sink_ != nullptr) {
        ai.ref_objective = r.objective;
        ai.ref_status = toString(r.status);
        (*agent_sink_)[j] = std::move(ai);
      } else {
        ci.ref_objective = r.objective;
        ci.ref_status = toString(r.status);
        (*central_sink_)[j] = std::move(ci);
      }
    }
    return r;
  }

 private:
  IpoptSolver ipopt_;
  std::set<int> samples_;
  std::map<int, AgentInstance>* agent_sink_;
  std::map<int, CentralInstance>* central_sink_;
  int count_ = 0;
};

Scenario twoAgentScenario() {
  // the paper's example without agent 3; the load shares 0.3 : 0.5 renormalized to sum to 1
  ScenarioSpec spec = paperScenario().spec();
  spec.name = "paper_two_agents";
  spec.agents.pop_back();
  const double total = spec.agents[0].load_share + spec.agents[1].load_share;
  for (AgentSpec& a : spec.agents) a.load_share /= total;
  return buildScenario(spec, "bench_solvers:paper_two_agents");
}

Scenario scenarioWithAgents(int n) {
  if (n == 2) return twoAgentScenario();
  if (n == 3) return paperScenario();
  if (n == 4) return loadScenarioFile(COTRANS_SCENARIO_DIR "/four_agents.yaml");
  throw std::invalid_argument("no scenario with " + std::to_string(n) + " agents");
}

std::mutex g_mutex;

// Captures (lazily, once per process) the decentralized and the centralized instances of the
// scenario with n agents.
const Capture& capture(int n_agents, ControllerKind kind) {
  static std::map<std::pair<int, int>, std::unique_ptr<Capture>> cache;
  std::lock_guard<std::mutex> lock(g_mutex);
  auto& slot = cache[{n_agents, static_cast<int>(kind)}];
  if (slot) return *slot;
  auto cap = std::make_unique<Capture>();
  cap->sc = scenarioWithAgents(n_agents);
  Scenario run = cap->sc;
  run = run.edited(
      [&](ScenarioSpec& e) { e.duration = (instantSample(kInstants - 1) + 1) * run.dt(); });
  const int na = run.team().agents();
  cap->agents.resize(static_cast<std::size_t>(na));
  ClosedLoopOptions opt;
  opt.solver = "ipopt";
  opt.make_solver = [&](int agent) -> std::unique_ptr<NlpSolver> {
    if (kind == ControllerKind::kCentralized)
      return std::make_unique<CapturingSolver>(run.solver(), nullptr, &cap->central);
    return std::make_unique<CapturingSolver>(
        run.solver(), &cap->agents[static_cast<std::size_t>(agent)], nullptr);
  };
  const auto t0 = Clock::now();
  const RunResult r = runClosedLoop(run, kind, opt);
  cap->capture_wall_s = std::chrono::duration<double>(Clock::now() - t0).count();
  int failures = 0;
  for (const AgentRunStats& a : r.agents) failures += a.failures;
  std::fprintf(stderr, "[capture] %s %s: %.1f s simulated in %.1f s wall, %d solver failures%s\n",
               cap->sc.name().c_str(),
               kind == ControllerKind::kCentralized ? "centralized" : "decentralized", r.sim_time_s,
               cap->capture_wall_s, failures, r.plant_failed ? " (PLANT FAILED)" : "");
  slot = std::move(cap);
  return *slot;
}

// ---------------------------------------------------------------------------------------------
// statistics

double quantile(std::vector<double> v, double q) {
  if (v.empty()) return std::nan("");
  std::sort(v.begin(), v.end());
  if (q == 0.5) {
    const std::size_t n = v.size();
    return n % 2 == 1 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
  }
  // nearest rank
  const auto rank = static_cast<std::size_t>(std::ceil(q * static_cast<double>(v.size())));
  return v[std::min(v.size(), std::max<std::size_t>(rank, 1)) - 1];
}

// Ipopt's medians of this process, by instance set (for speedup_vs_ipopt)
std::map<std::string, double>& ipoptMedians() {
  static std::map<std::string, double> m;
  return m;
}

/// Accumulates the timed calls of one benchmark.
struct Recorder {
  std::vector<double> total_us, cpu_us, prep_us, feedback_us;
  std::map<std::string, int> status;
  int unusable = 0, rti_full = 0, calls = 0;
  double iterations = 0.0, qp_iterations = 0.0;

  void add(const NlpSolveResult& r, bool rti) {
    ++calls;
    ++status[toString(r.status)];
    if (!usableSolve(r)) ++unusable;
    iterations += r.iterations;
    qp_iterations += r.qp_iterations;
    if (rti) {
      if (r.preparation_time_s > 0.0) {
        prep_us.push_back(1e6 * r.preparation_time_s);
        feedback_us.push_back(1e6 * r.feedback_time_s);
      } else {
        ++rti_full;
      }
    }
  }

  void report(benchmark::State& st, const std::string& solver, const std::string& key) {
    const double med = quantile(total_us, 0.5);
    st.counters["median_us"] = med;
    // in model evaluations of the paper's robot, every problem's (in_evaluations.hpp), on the
    // wall clock as the times: a solve's work runs on the pool's threads too
    const double unit_us = 1e6 * evaluationUnit(paperScenario().team().robots[0],
                                                EvaluationCostSettings::Clock::kWall);
    st.counters["median_evals"] = med / unit_us;
    st.counters["p99_evals"] = quantile(total_us, 0.99) / unit_us;
    st.counters["p99_us"] = quantile(total_us, 0.99);
    st.counters["max_us"] =
        total_us.empty() ? 0.0 : *std::max_element(total_us.begin(), total_us.end());
    st.counters["samples"] = static_cast<double>(total_us.size());
    st.counters["cpu_median_us"] = quantile(cpu_us, 0.5);
    st.counters["cpu_p99_us"] = quantile(cpu_us, 0.99);
    if (calls > 0) {
      st.counters["iters_mean"] = iterations / calls;
      if (solver != "ipopt") st.counters["qp_iters_mean"] = qp_iterations / calls;
    }
    st.counters["unusable"] = unusable;
    for (const auto& [s, n] : status) st.counters["st_" + s] = n;
    if (solver == "sqp-rti") {
      st.counters["rti_full_solves"] = rti_full;
      if (!prep_us.empty()) {
        st.counters["prep_median_us"] = quantile(prep_us, 0.5);
        st.counters["prep_p99_us"] = quantile(prep_us, 0.99);
        st.counters["feedback_median_us"] = quantile(feedback_us, 0.5);
        st.counters["prep_median_evals"] = quantile(prep_us, 0.5) / unit_us;
        st.counters["feedback_median_evals"] = quantile(feedback_us, 0.5) / unit_us;
        st.counters["feedback_p99_us"] = quantile(feedback_us, 0.99);
      }
    }
    if (solver == "ipopt") {
      ipoptMedians()[key] = med;
    } else if (const auto it = ipoptMedians().find(key); it != ipoptMedians().end()) {
      st.counters["speedup_vs_ipopt"] = it->second / med;
      if (solver == "sqp-rti" && !feedback_us.empty())
        st.counters["feedback_speedup_vs_ipopt"] = it->second / quantile(feedback_us, 0.5);
    }
  }
};

std::unique_ptr<NlpSolver> solverFor(const std::string& name, const Scenario& sc) {
  return makeSolver(name, sc.solver());
}

// ---------------------------------------------------------------------------------------------
// instances ready to solve

/// One agent's OCP as the closed loop builds it, with the captured instants.
struct AgentProblem {
  std::unique_ptr<AgentOcp> ocp;
  std::vector<const AgentInstance*> inst;  ///< the kInstants captured instants
};

AgentProblem agentProblem(const Capture& cap, int agent) {
  AgentProblem p;
  p.ocp = std::make_unique<AgentOcp>(cap.sc.agents()[static_cast<std::size_t>(agent)],
                                     cap.sc.settingsOf(agent));
  const auto& m = cap.agents[static_cast<std::size_t>(agent)];
  for (int c = 0; c < kInstants; ++c) {
    const auto it = m.find(instantSample(c));
    if (it == m.end()) throw std::runtime_error("capture: instant missing");
    p.inst.push_back(&it->second);
  }
  // the closed loop replaces the leader's P (lqrTerminalWeight); followers keep theirs
  if (agent == 0 && cap.sc.settingsOf(0).lqr_terminal_weight)
    p.ocp->setTerminalWeight(p.inst.front()->P);
  return p;
}

struct CentralProblem {
  std::unique_ptr<CentralizedOcp> ocp;
  std::vector<const CentralInstance*> inst;
};

CentralProblem centralProblem(const Capture& cap) {
  CentralProblem p;
  // as CentralizedController builds it
  p.ocp = std::make_unique<CentralizedOcp>(cap.sc.team(), cap.sc.agents(), cap.sc.settingsOf(0),
                                           cap.sc.agentSettings());
  for (int c = 0; c < kInstants; ++c) {
    const auto it = cap.central.find(instantSample(c));
    if (it == cap.central.end()) throw std::runtime_error("capture: instant missing");
    p.inst.push_back(&it->second);
  }
  if (cap.sc.settingsOf(0).lqr_terminal_weight) p.ocp->setTerminalWeight(p.inst.front()->P);
  return p;
}

// |objective - closed loop's objective| / (1 + |closed loop's|): the replayed problem is the
// closed loop's when Ipopt finds the same solution from the same start
double objectiveDeviation(double obj, double ref, int sample) {
  const double d = std::abs(obj - ref) / (1.0 + std::abs(ref));
  if (std::getenv("BENCH_SOLVERS_DEBUG") != nullptr)
    std::fprintf(stderr, "[replay] sample %d: objective %.10g, closed loop %.10g\n", sample, obj,
                 ref);
  return d;
}

double processCpuSeconds() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

struct Timing {
  double wall = 0.0, cpu = 0.0;  ///< seconds
  Timing& operator+=(const Timing& o) {
    wall += o.wall;
    cpu += o.cpu;
    return *this;
  }
};

// Times one solve of `nlp` from `start` (wall and process CPU time), its report into `rec`.
// (No benchmark::DoNotOptimize(r.objective): with benchmark 1.7.1 and GCC, DoNotOptimize on a
// non-const double lvalue returned garbage in r.objective afterwards; the solve has side
// effects enough not to be optimized away.)
Timing timedSolve(NlpSolver& solver, Nlp& nlp, const NlpPoint& start, Recorder& rec, bool rti,
                  NlpSolveResult* out = nullptr) {
  const double c0 = processCpuSeconds();
  const auto t0 = Clock::now();
  NlpSolveResult r = solver.solve(nlp, start);
  Timing t;
  t.wall = std::chrono::duration<double>(Clock::now() - t0).count();
  t.cpu = processCpuSeconds() - c0;
  rec.add(r, rti);
  if (out != nullptr) *out = std::move(r);
  return t;
}

// ---------------------------------------------------------------------------------------------
// 1. per-solve time of the leader, a follower and the centralized problem

void BM_Solve(benchmark::State& st, const std::string& problem, const std::string& solver) {
  const bool central = problem == "central";
  const Capture& cap =
      capture(3, central ? ControllerKind::kCentralized : ControllerKind::kDecentralized);
  const bool rti = solver == "sqp-rti";
  std::unique_ptr<NlpSolver> s = solverFor(solver, cap.sc);
  Recorder rec;
  double max_obj_dev = 0.0;
  if (central) {
    CentralProblem p = centralProblem(cap);
    if (rti) {  // an RTI scheme starts from a converged solve: untimed, on the first instant
      p.ocp->input() = p.inst[0]->input;
      s->solve(*p.ocp, p.inst[0]->start);
    }
    int c = 0;
    for (auto _ : st) {
      const CentralInstance& in = *p.inst[static_cast<std::size_t>(c)];
      p.ocp->input() = in.input;
      NlpSolveResult r;
      const Timing t = timedSolve(*s, *p.ocp, in.start, rec, rti, &r);
      if (solver == "ipopt")
        max_obj_dev =
            std::max(max_obj_dev, objectiveDeviation(r.objective, in.ref_objective, in.sample));
      st.SetIterationTime(t.wall);
      rec.total_us.push_back(1e6 * t.wall);
      rec.cpu_us.push_back(1e6 * t.cpu);
      c = (c + 1) % kInstants;
    }
  } else {
    const int agent = problem == "leader" ? 0 : 1;
    AgentProblem p = agentProblem(cap, agent);
    if (rti) {
      p.ocp->input() = p.inst[0]->input;
      s->solve(*p.ocp, p.inst[0]->start);
    }
    int c = 0;
    for (auto _ : st) {
      const AgentInstance& in = *p.inst[static_cast<std::size_t>(c)];
      p.ocp->input() = in.input;
      NlpSolveResult r;
      const Timing t = timedSolve(*s, *p.ocp, in.start, rec, rti, &r);
      if (solver == "ipopt")  // the replay must be the closed loop's problem
        max_obj_dev =
            std::max(max_obj_dev, objectiveDeviation(r.objective, in.ref_objective, in.sample));
      st.SetIterationTime(t.wall);
      rec.total_us.push_back(1e6 * t.wall);
      rec.cpu_us.push_back(1e6 * t.cpu);
      c = (c + 1) % kInstants;
    }
  }
  rec.report(st, solver, "solve/" + problem);
  if (solver == "ipopt") st.counters["replay_obj_reldev"] = max_obj_dev;
  st.counters["instants"] = kInstants;
}

// ---------------------------------------------------------------------------------------------
// 4. paired speedups: every iteration solves one instant with Ipopt, SQP and RTI back to back,
// so that the ratios (median over iterations of t_ipopt / t_solver) see the same machine load

void BM_SolveRatio(benchmark::State& st, const std::string& problem) {
  const bool central = problem == "central";
  const Capture& cap =
      capture(3, central ? ControllerKind::kCentralized : ControllerKind::kDecentralized);
  std::vector<std::unique_ptr<NlpSolver>> s;
  for (const char* name : {"ipopt", "sqp", "sqp-rti"}) s.push_back(solverFor(name, cap.sc));
  std::unique_ptr<AgentOcp> aocp;
  std::unique_ptr<CentralizedOcp> cocp;
  std::vector<const AgentInstance*> ainst;
  std::vector<const CentralInstance*> cinst;
  Nlp* nlp = nullptr;
  if (central) {
    CentralProblem p = centralProblem(cap);
    cocp = std::move(p.ocp);
    cinst = p.inst;
    nlp = cocp.get();
  } else {
    AgentProblem p = agentProblem(cap, problem == "leader" ? 0 : 1);
    aocp = std::move(p.ocp);
    ainst = p.inst;
    nlp = aocp.get();
  }
  auto load = [&](int c) -> const NlpPoint& {
    const auto uc = static_cast<std::size_t>(c);
    if (central) {
      cocp->input() = cinst[uc]->input;
      return cinst[uc]->start;
    }
    aocp->input() = ainst[uc]->input;
    return ainst[uc]->start;
  };
  s[2]->solve(*nlp, load(0));  // RTI starts from a converged solve (untimed)
  Recorder rec[3];
  std::vector<double> r_sqp, r_rti, r_fb;
  int c = 0;
  for (auto _ : st) {
    Timing t[3];
    NlpSolveResult rti;
    for (int k = 0; k < 3; ++k) {
      const NlpPoint& start = load(c);
      t[k] = timedSolve(*s[static_cast<std::size_t>(k)], *nlp, start, rec[k], k == 2,
                        k == 2 ? &rti : nullptr);
      rec[k].total_us.push_back(1e6 * t[k].wall);
      rec[k].cpu_us.push_back(1e6 * t[k].cpu);
    }
    r_sqp.push_back(t[0].wall / t[1].wall);
    r_rti.push_back(t[0].wall / t[2].wall);
    if (rti.preparation_time_s > 0.0) r_fb.push_back(t[0].wall / rti.feedback_time_s);
    st.SetIterationTime(t[0].wall + t[1].wall + t[2].wall);
    c = (c + 1) % kInstants;
  }
  const char* names[3] = {"ipopt", "sqp", "rti"};
  for (int k = 0; k < 3; ++k) {
    const std::string n = names[k];
    st.counters[n + "_median_us"] = quantile(rec[k].total_us, 0.5);
    st.counters[n + "_p99_us"] = quantile(rec[k].total_us, 0.99);
    st.counters[n + "_cpu_median_us"] = quantile(rec[k].cpu_us, 0.5);
    st.counters[n + "_unusable"] = rec[k].unusable;
    for (const auto& [status, count] : rec[k].status) st.counters[n + "_st_" + status] = count;
  }
  st.counters["rti_prep_median_us"] = quantile(rec[2].prep_us, 0.5);
  st.counters["rti_feedback_median_us"] = quantile(rec[2].feedback_us, 0.5);
  st.counters["rti_feedback_p99_us"] = quantile(rec[2].feedback_us, 0.99);
  st.counters["rti_full_solves"] = rec[2].rti_full;
  st.counters["speedup_sqp"] = quantile(r_sqp, 0.5);
  st.counters["speedup_rti"] = quantile(r_rti, 0.5);
  st.counters["speedup_rti_feedback"] = quantile(r_fb, 0.5);
  st.counters["speedup_sqp_of_medians"] =
      quantile(rec[0].total_us, 0.5) / quantile(rec[1].total_us, 0.5);
  st.counters["speedup_rti_of_medians"] =
      quantile(rec[0].total_us, 0.5) / quantile(rec[2].total_us, 0.5);
  st.counters["instants"] = kInstants;
}

// ---------------------------------------------------------------------------------------------
// 3a. the leader's problem vs the horizon

/// The leader's problem at horizon N on the captured paper states: the scenario rebuilt with
/// that horizon (every agent), the captured input with the other agents' volumes (for the
/// leader: their current volumes at every node) extended to N + 1 nodes, and the closed loop's
/// warm start: the Ipopt solution of the previous sampling instant at horizon N (untimed,
/// itself started from the captured plan extended by holding u_ref), shifted by one stage.
struct HorizonProblem {
  Scenario sc;
  std::unique_ptr<AgentOcp> ocp;
  std::vector<AgentOcpInput> input;
  std::vector<NlpPoint> start;
  int warmup_failures = 0;
  double setup_s = 0.0;
};

AgentOcpInput atHorizon(const AgentOcpInput& in, int N) {
  AgentOcpInput out = in;
  out.others.assign(static_cast<std::size_t>(N + 1), in.others.front());
  return out;
}

const HorizonProblem& horizonProblem(int N) {
  static std::map<int, std::unique_ptr<HorizonProblem>> cache;
  const Capture& cap = capture(3, ControllerKind::kDecentralized);
  std::lock_guard<std::mutex> lock(g_mutex);
  auto& slot = cache[N];
  if (slot) return *slot;
  const auto t0 = Clock::now();
  auto hp = std::make_unique<HorizonProblem>();
  ScenarioSpec spec = cap.sc.spec();
  spec.horizon = N;
  hp->sc = buildScenario(spec, "bench_solvers:paper_N" + std::to_string(N));
  const AgentOcpSettings& os = hp->sc.settingsOf(0);
  hp->ocp = std::make_unique<AgentOcp>(hp->sc.agents()[0], os);
  // the LQR terminal weight depends on h, Q, R and the goal only, not on N: the captured one
  hp->ocp->setTerminalWeight(cap.agents[0].begin()->second.P);
  const int N0 = cap.sc.settingsOf(0).horizon;
  const int nx = hp->sc.agents()[0].nx(), m = hp->sc.agents()[0].m();
  IpoptSolver ipopt(hp->sc.solver());
  AgentOcp& ocp = *hp->ocp;
  for (int c = 0; c < kInstants; ++c) {
    const AgentInstance& prev = cap.agents[0].at(instantSample(c) - 1);
    const AgentInstance& cur = cap.agents[0].at(instantSample(c));
    ocp.input() = atHorizon(prev.input, N);
    // the captured start, extended (or cut) to N stages
    NlpPoint s0;
    s0.w.resize(ocp.numVariables());
    const int keep = std::min(N, N0);
    s0.w.head(ocp.stateIndex(keep) + nx) = prev.start.w.head(ocp.stateIndex(keep) + nx);
    for (int k = keep; k < N; ++k) {
      const VecX<double> x = s0.w.segment(ocp.stateIndex(k), nx);
      s0.w.segment(ocp.inputIndex(k), m) = ocp.input().u_ref;
      s0.w.segment(ocp.stateIndex(k + 1), nx) = ocp.integrate(x, ocp.input().u_ref);
    }
    if (ocp.numVariables() > ocp.stateIndex(N) + nx)  // trailing slack (soft terminal set)
      s0.w.tail(ocp.numVariables() - ocp.stateIndex(N) - nx).setZero();
    const NlpSolveResult r = ipopt.solve(ocp, s0);
    NlpPoint start;
    if (usableSolve(r)) {
      start.w = shiftPlan(r.point.w, N, nx, m);
    } else {
      ++hp->warmup_failures;
      start.w = shiftPlan(s0.w, N, nx, m);
    }
    AgentOcpInput in = atHorizon(cur.input, N);
    start.w.segment(ocp.stateIndex(0), nx) = in.x0;
    hp->input.push_back(std::move(in));
    hp->start.push_back(std::move(start));
  }
  hp->setup_s = std::chrono::duration<double>(Clock::now() - t0).count();
  std::fprintf(stderr,
               "[horizon] N = %d: %d variables, %d constraints, warm-up %.1f s, %d failed\n", N,
               ocp.numVariables(), ocp.numConstraints(), hp->setup_s, hp->warmup_failures);
  slot = std::move(hp);
  return *slot;
}

void BM_Horizon(benchmark::State& st, const std::string& solver) {
  const int N = static_cast<int>(st.range(0));
  const HorizonProblem& hp = horizonProblem(N);
  AgentOcp& ocp = *hp.ocp;
  const bool rti = solver == "sqp-rti";
  std::unique_ptr<NlpSolver> s = solverFor(solver, hp.sc);
  if (rti) {
    ocp.input() = hp.input[0];
    s->solve(ocp, hp.start[0]);
  }
  Recorder rec;
  int c = 0;
  for (auto _ : st) {
    ocp.input() = hp.input[static_cast<std::size_t>(c)];
    const Timing t = timedSolve(*s, ocp, hp.start[static_cast<std::size_t>(c)], rec, rti);
    st.SetIterationTime(t.wall);
    rec.total_us.push_back(1e6 * t.wall);
    rec.cpu_us.push_back(1e6 * t.cpu);
    c = (c + 1) % kInstants;
  }
  rec.report(st, solver, "horizon/" + std::to_string(N));
  st.counters["N"] = N;
  st.counters["nw"] = ocp.numVariables();
  st.counters["ng"] = ocp.numConstraints();
  st.counters["warmup_failures"] = hp.warmup_failures;
}

// ---------------------------------------------------------------------------------------------
// 3b. per-sample compute vs the number of agents

void BM_Agents(benchmark::State& st, ControllerKind kind, const std::string& solver) {
  const int n = static_cast<int>(st.range(0));
  const Capture& cap = capture(n, kind);
  const bool rti = solver == "sqp-rti";
  Recorder rec;  // total_us: per-sample compute (every agent's solve, in priority order)
  std::vector<double> leader_us, followers_us;
  int nw = 0;
  if (kind == ControllerKind::kCentralized) {
    CentralProblem p = centralProblem(cap);
    nw = p.ocp->numVariables();
    std::unique_ptr<NlpSolver> s = solverFor(solver, cap.sc);
    if (rti) {
      p.ocp->input() = p.inst[0]->input;
      s->solve(*p.ocp, p.inst[0]->start);
    }
    int c = 0;
    for (auto _ : st) {
      const CentralInstance& in = *p.inst[static_cast<std::size_t>(c)];
      p.ocp->input() = in.input;
      const Timing t = timedSolve(*s, *p.ocp, in.start, rec, rti);
      st.SetIterationTime(t.wall);
      rec.total_us.push_back(1e6 * t.wall);
      rec.cpu_us.push_back(1e6 * t.cpu);
      c = (c + 1) % kInstants;
    }
  } else {
    const int na = cap.sc.team().agents();
    std::vector<AgentProblem> p;
    std::vector<std::unique_ptr<NlpSolver>> s;
    for (int i = 0; i < na; ++i) {
      p.push_back(agentProblem(cap, i));
      nw += p.back().ocp->numVariables();
      s.push_back(solverFor(solver, cap.sc));
      if (rti) {
        p.back().ocp->input() = p.back().inst[0]->input;
        s.back()->solve(*p.back().ocp, p.back().inst[0]->start);
      }
    }
    int c = 0;
    for (auto _ : st) {
      Timing total;
      double fol = 0.0;
      for (int i = 0; i < na; ++i) {
        AgentProblem& pi = p[static_cast<std::size_t>(i)];
        const AgentInstance& in = *pi.inst[static_cast<std::size_t>(c)];
        pi.ocp->input() = in.input;
        const Timing t = timedSolve(*s[static_cast<std::size_t>(i)], *pi.ocp, in.start, rec, rti);
        total += t;
        if (i == 0)
          leader_us.push_back(1e6 * t.wall);
        else
          fol += t.wall;
      }
      followers_us.push_back(1e6 * fol);
      st.SetIterationTime(total.wall);
      rec.total_us.push_back(1e6 * total.wall);
      rec.cpu_us.push_back(1e6 * total.cpu);
      c = (c + 1) % kInstants;
    }
  }
  const std::string k = kind == ControllerKind::kCentralized ? "central" : "decentral";
  rec.report(st, solver, "agents/" + k + "/" + std::to_string(n));
  if (!leader_us.empty()) {
    st.counters["leader_median_us"] = quantile(leader_us, 0.5);
    st.counters["followers_median_us"] = quantile(followers_us, 0.5);
  }
  st.counters["agents"] = n;
  st.counters["nw_total"] = nw;
}

// ---------------------------------------------------------------------------------------------
// 2. the whole paper run

// The decentralized sqp-rti run with and without the background preparation (prefetched stage
// sensitivities), alternately, three times each: the medians and their ratio in the same run,
// and whether the two runs are the same run (they must be: bit-identical final states).
void BM_WholeRunPrefetch(benchmark::State& st) {
  const Scenario base = paperScenario();
  auto run = [&](bool prefetch) {
    Scenario sc = base;
    sc = sc.withAgentSettingsEdited([&](int, AgentOcpSettings& a) { a.prefetch = prefetch; });
    ClosedLoopOptions opt;
    opt.solver = "sqp-rti";
    return runDecentralized(sc, opt);
  };
  std::vector<double> on, off;
  bool same = true;
  for (auto _ : st) {
    for (int rep = 0; rep < 3; ++rep) {
      const RunResult a = run(false), b = run(true);
      off.push_back(a.wall_time_s);
      on.push_back(b.wall_time_s);
      const TrajectorySample &sa = a.samples.back(), &sb = b.samples.back();
      for (std::size_t i = 0; i < sa.q.size(); ++i)
        same = same && sa.q[i] == sb.q[i] && sa.qd[i] == sb.qd[i];
    }
    st.SetIterationTime(quantile(on, 0.5));
  }
  st.counters["with_s"] = quantile(on, 0.5);
  st.counters["without_s"] = quantile(off, 0.5);
  st.counters["speedup"] = quantile(off, 0.5) / quantile(on, 0.5);
  st.counters["identical"] = same ? 1 : 0;
}
BENCHMARK(BM_WholeRunPrefetch)->Iterations(1)->UseManualTime()->Unit(benchmark::kSecond);

void BM_WholeRun(benchmark::State& st, ControllerKind kind, const std::string& solver) {
  const Scenario sc = paperScenario();
  ClosedLoopOptions opt;
  opt.solver = solver;
  RunResult r;
  for (auto _ : st) {
    r = runClosedLoop(sc, kind, opt);
    st.SetIterationTime(r.wall_time_s);
  }
  // compute per sampling instant: every agent's solve (they run one after the other)
  const std::size_t samples = r.agents.front().solve_ms.size();
  std::vector<double> per_sample(samples, 0.0), leader, followers;
  std::vector<double> prep, feedback;  // real-time iterations: every solve that took that path
  std::map<std::string, int> status;
  double solve_total_ms = 0.0;
  int failures = 0, fallbacks = 0, infeasible = 0, brakes = 0, not_solved = 0;
  for (std::size_t i = 0; i < r.agents.size(); ++i) {
    const AgentRunStats& a = r.agents[i];
    for (std::size_t j = 0; j < samples; ++j) {
      per_sample[j] += a.solve_ms[j];
      solve_total_ms += a.solve_ms[j];
      (i == 0 ? leader : followers).push_back(a.solve_ms[j]);
      if (j < a.preparation_ms.size() && a.preparation_ms[j] > 0.0) {
        prep.push_back(a.preparation_ms[j]);
        feedback.push_back(a.feedback_ms[j]);
      }
    }
    for (std::size_t k = 0; k < a.status.size(); ++k) ++status[a.statusName(k)];
    failures += a.failures;
    fallbacks += a.fallbacks;
    infeasible += a.infeasible;
    brakes += a.brakes;
    for (const std::optional<SolveStatus>& s : a.status) not_solved += s != SolveStatus::kSolved;
  }
  st.counters["wall_s"] = r.wall_time_s;
  st.counters["sim_s"] = r.sim_time_s;
  st.counters["sample_p50_ms"] = quantile(per_sample, 0.5);
  st.counters["sample_p99_ms"] = quantile(per_sample, 0.99);
  st.counters["sample_max_ms"] = *std::max_element(per_sample.begin(), per_sample.end());
  if (kind == ControllerKind::kDecentralized) {
    st.counters["leader_p50_ms"] = quantile(leader, 0.5);
    st.counters["follower_p50_ms"] = quantile(followers, 0.5);
  }
  st.counters["solve_total_s"] = 1e-3 * solve_total_ms;
  st.counters["other_s"] = r.wall_time_s - 1e-3 * solve_total_ms;  // plant, measurements, setup
  std::vector<double> prefetch;
  for (const AgentRunStats& a : r.agents)
    for (double v : a.prefetch_ms)
      if (v > 0.0) prefetch.push_back(v);
  if (!prefetch.empty()) st.counters["prefetch_p50_ms"] = quantile(prefetch, 0.5);  // background
  if (!prep.empty()) {
    st.counters["rti_solves"] = static_cast<double>(prep.size());
    st.counters["prep_p50_ms"] = quantile(prep, 0.5);
    st.counters["feedback_p50_ms"] = quantile(feedback, 0.5);
    st.counters["feedback_p99_ms"] = quantile(feedback, 0.99);
  }
  for (const auto& [name, n] : status) st.counters["st_" + name] = n;
  st.counters["failures"] = failures;
  st.counters["fallbacks"] = fallbacks;
  st.counters["brakes"] = brakes;
  st.counters["infeasible"] = infeasible;
  st.counters["not_solved"] = not_solved;
  st.counters["converged"] = r.converged ? 1 : 0;
  st.counters["t_converge_s"] = r.time_to_converge_s;
  st.counters["plant_failed"] = r.plant_failed ? 1 : 0;
  st.counters["min_obst_clear_m"] = r.min_obstacle_clearance_m;
}

// ---------------------------------------------------------------------------------------------
// registration (solvers in this order: Ipopt first, for speedup_vs_ipopt)

const std::vector<std::string>& solvers() {
  static const std::vector<std::string> s = {"ipopt", "sqp", "sqp-rti"};
  return s;
}

// timed iterations (multiples of kInstants), sized to keep each benchmark under about 20 s
int solveIterations(const std::string& problem, const std::string& solver) {
  if (solver == "ipopt") return problem == "central" ? 60 : 150;
  return problem == "central" ? 200 : 500;
}

int horizonIterations(const std::string& solver, int N) {
  if (solver == "ipopt") return N >= 20 ? 20 : 50;
  return N >= 40 ? 50 : 100;
}

int agentsIterations(ControllerKind kind, const std::string& solver) {
  if (solver == "ipopt") return kind == ControllerKind::kCentralized ? 30 : 50;
  return 100;
}

const bool registered = [] {
  for (const char* problem : {"leader", "follower", "central"})
    for (const std::string& s : solvers())
      benchmark::RegisterBenchmark(("BM_Solve/" + std::string(problem) + "/" + s).c_str(), BM_Solve,
                                   problem, s)
          ->Iterations(solveIterations(problem, s))
          ->UseManualTime()
          ->Unit(benchmark::kMillisecond);
  for (const char* problem : {"leader", "follower", "central"})
    benchmark::RegisterBenchmark(("BM_SolveRatio/" + std::string(problem)).c_str(), BM_SolveRatio,
                                 problem)
        ->Iterations(std::string(problem) == "central" ? 40 : 100)
        ->UseManualTime()
        ->Unit(benchmark::kMillisecond);
  for (const std::string& s : solvers())
    for (int N : {5, 10, 20, 40})
      benchmark::RegisterBenchmark(("BM_Horizon/" + s).c_str(), BM_Horizon, s)
          ->ArgName("N")
          ->Arg(N)
          ->Iterations(horizonIterations(s, N))
          ->UseManualTime()
          ->Unit(benchmark::kMillisecond);
  for (ControllerKind kind : {ControllerKind::kDecentralized, ControllerKind::kCentralized}) {
    const std::string k = kind == ControllerKind::kCentralized ? "centralized" : "decentralized";
    for (const std::string& s : solvers())
      for (int n : {2, 3, 4})
        benchmark::RegisterBenchmark(("BM_Agents/" + k + "/" + s).c_str(), BM_Agents, kind, s)
            ->ArgName("agents")
            ->Arg(n)
            ->Iterations(agentsIterations(kind, s))
            ->UseManualTime()
            ->Unit(benchmark::kMillisecond);
  }
  for (ControllerKind kind : {ControllerKind::kDecentralized, ControllerKind::kCentralized}) {
    const std::string k = kind == ControllerKind::kCentralized ? "centralized" : "decentralized";
    for (const std::string& s : solvers())
      benchmark::RegisterBenchmark(("BM_WholeRun/" + k + "/" + s).c_str(), BM_WholeRun, kind, s)
          ->Iterations(1)
          ->UseManualTime()
          ->Unit(benchmark::kSecond);
  }
  return true;
}();

}  // namespace
}  // namespace cotrans
