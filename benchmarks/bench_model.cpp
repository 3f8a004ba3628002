// Cost of one evaluation of the model terms the controllers and the plant call, for the paper's
// example agent (n = 4, m = 4) and the aerial manipulator (n = 9, m = 6). The counter
// "evaluations" is each in model evaluations (in_evaluations.hpp): BM_AgentTerms is 1 by
// definition, up to the noise of two measurements.
#include <array>
#include <memory>
#include <utility>
#include <vector>

#include <benchmark/benchmark.h>

#include "cotrans/common/math.hpp"
#include "cotrans/io/scenario_yaml.hpp"
#include "cotrans/model/agent_terms_derivatives.hpp"
#include "cotrans/model/constraints.hpp"
#include "cotrans/model/coupled.hpp"
#include "cotrans/model/coupled_jacobian.hpp"
#include "cotrans/model/distance.hpp"
#include "cotrans/model/team.hpp"
#include "cotrans/ocp/agent_ocp.hpp"
#include "cotrans/sim/plant_fallback.hpp"
#include "in_evaluations.hpp"

namespace cotrans {
namespace {

CoupledAgentModel agentModel(int which) {
  if (which == 0) return paperScenario().agents()[0];
  CoupledAgentModel a;
  a.robot = makeFloatingBaseManipulator("aerial", defaultAerialManipulatorParams());
  a.object.task = a.robot.task;
  a.c = 0.5;
  return a;
}

VecX<double> state(const CoupledAgentModel& a) {
  VecX<double> x = VecX<double>::Constant(a.nx(), 0.3);
  if (a.nq() == 4) x.head(4) << 0.5, 0.0, 0.785, 0.785;
  return x;
}

void BM_AgentTerms(benchmark::State& st) {
  const CoupledAgentModel a = agentModel(static_cast<int>(st.range(0)));
  RobotData d(a.robot);
  const VecX<double> x = state(a);
  const InEvaluations ev(st, a.robot);
  for (auto _ : st) {
    computeAgentTerms(a.robot, d, x.head(a.nq()), x.tail(a.nq()));
    benchmark::DoNotOptimize(d.M.data());
  }
}
BENCHMARK(BM_AgentTerms)->Arg(0)->Arg(1);

void BM_CoupledDynamics(benchmark::State& st) {
  const CoupledAgentModel a = agentModel(static_cast<int>(st.range(0)));
  CoupledAgentData d(a);
  const VecX<double> x = state(a);
  const VecT<double> u = VecT<double>::Constant(a.m(), 1.0);
  const InEvaluations ev(st, a.robot);
  for (auto _ : st) {
    coupledDynamics(a, d, x, u);
    benchmark::DoNotOptimize(d.xdot.data());
  }
}
BENCHMARK(BM_CoupledDynamics)->Arg(0)->Arg(1);

// f~ and its Jacobians (f, A = d f~/dx, B = d f~/du) by `fn` with a workspace W built from the
// agent of Arg 0 (CoupledAgentDataTpl<S> for AD of scalar S, CoupledJacobianWork)
template <class W, class Fn>
void runJacobian(benchmark::State& st, Fn&& fn) {
  const CoupledAgentModel a = agentModel(static_cast<int>(st.range(0)));
  auto c = std::make_unique<W>(a);
  const VecX<double> x = state(a);
  const VecT<double> u = VecT<double>::Constant(a.m(), 1.0);
  VecX<double> f;
  MatD A, B;
  const InEvaluations ev(st, a.robot);
  for (auto _ : st) {
    fn(a, *c, x, u, f, A, B);
    benchmark::DoNotOptimize(A.data());
  }
}

void BM_CoupledDynamicsDerivatives(benchmark::State& st) {
  runJacobian<CoupledAgentDataTpl<AD>>(
      st, [](const auto& a, auto& c, const auto& x, const auto& u, auto& f, auto& A, auto& B) {
        coupledDynamicsDerivatives(a, c, x, u, f, A, B);
      });
}
BENCHMARK(BM_CoupledDynamicsDerivatives)->Arg(0)->Arg(1);

// Where an AD derivative evaluation of the paper agent's coupled dynamics spends its time:
// the AD scalars seeded with nx + m = 12 directions, as AgentOcp seeds a stage. Compare with
// BM_AgentTerms/0 and BM_CoupledDynamics/0 (the same code on doubles).
template <class Fn>
void runOnAD(benchmark::State& st, Fn&& fn) {
  const CoupledAgentModel a = agentModel(0);
  auto ad = std::make_unique<CoupledAgentDataTpl<AD>>(a);
  const VecX<double> x = state(a);
  const VecT<double> u = VecT<double>::Constant(a.m(), 1.0);
  const int total = a.nx() + a.m();
  VecX<AD> xa(a.nx());
  VecT<AD> ua(a.m());
  seedAD(xa, x, 0, total);
  seedAD(ua, u, a.nx(), total);
  const InEvaluations ev(st, a.robot);
  for (auto _ : st) {
    fn(a, *ad, xa, ua);
    benchmark::DoNotOptimize(ad->xdot.data());
    benchmark::DoNotOptimize(ad->robot.M.data());
  }
}
void BM_AgentTermsAD(benchmark::State& st) {
  runOnAD(st, [](const CoupledAgentModel& a, CoupledAgentDataTpl<AD>& d, const VecX<AD>& x,
                 const VecT<AD>&) {
    computeAgentTerms(a.robot, d.robot, x.head(a.nq()), x.tail(a.nq()));
  });
}
BENCHMARK(BM_AgentTermsAD);
// The agent terms and their first derivatives with respect to the 2n directions of [q; qd]:
// in closed form (computeAgentTerms in doubles, then computeAgentTermsDerivatives:
// model/agent_terms_derivatives.hpp) against forward-mode AD, computeAgentTerms in Dual<8> in
// ceil(2n / 8) passes, the scalar and the passes AgentOcp uses (the paper agent: one pass of 8
// directions; the aerial manipulator: three passes for 18). Arg 0: paper agent, 1: aerial.
void BM_AgentTermsDerivatives(benchmark::State& st) {
  const CoupledAgentModel a = agentModel(static_cast<int>(st.range(0)));
  const int n = a.nq();
  RobotData d(a.robot);
  AgentTermsDerivatives out(a.robot);
  const VecX<double> x = state(a);
  const VecJ<double> q = x.head(n), qd = x.tail(n);
  const InEvaluations ev(st, a.robot);
  for (auto _ : st) {
    computeAgentTerms(a.robot, d, q, qd);
    computeAgentTermsDerivatives(a.robot, d, q, qd, out);
    benchmark::DoNotOptimize(out.dCv_dq.data());
  }
}
BENCHMARK(BM_AgentTermsDerivatives)->Arg(0)->Arg(1);
void BM_AgentTermsDual8(benchmark::State& st) {
  const CoupledAgentModel a = agentModel(static_cast<int>(st.range(0)));
  const int n = a.nq();
  auto d = std::make_unique<RobotDataTpl<Dual<8>>>(a.robot);
  const VecX<double> x = state(a);
  VecX<Dual<8>> xs(2 * n);
  const InEvaluations ev(st, a.robot);
  for (auto _ : st) {
    for (int first = 0; first < 2 * n; first += 8) {
      seedPass<8>(xs, x, first);
      computeAgentTerms(a.robot, *d, xs.head(n), xs.tail(n));
      benchmark::DoNotOptimize(d->M.data());
    }
  }
}
BENCHMARK(BM_AgentTermsDual8)->Arg(0)->Arg(1);
void BM_CoupledTermsAD(benchmark::State& st) {
  runOnAD(st, [](const CoupledAgentModel& a, CoupledAgentDataTpl<AD>& d, const VecX<AD>& x,
                 const VecT<AD>&) { computeCoupledTerms(a, d, x.head(a.nq()), x.tail(a.nq())); });
}
BENCHMARK(BM_CoupledTermsAD);
void BM_CoupledDynamicsAD(benchmark::State& st) {
  runOnAD(st, [](const CoupledAgentModel& a, CoupledAgentDataTpl<AD>& d, const VecX<AD>& x,
                 const VecT<AD>& u) { coupledDynamics(a, d, x, u); });
}
BENCHMARK(BM_CoupledDynamicsAD);

// What the agent OCP uses (AgentOcp::dynamicsJacobian): by default the agent terms'
// derivatives in closed form and the object and grasp part in passes of fixed-size dual
// numbers (coupledDynamicsJacobianAnalytic), d f~/du in closed form. Compare with
// BM_CoupledDynamicsAD (one pass of 12 dynamic-size directions, the same Jacobian) and
// BM_CoupledDynamics/0 (doubles).
AgentOcpSettings benchOcpSettings(const CoupledAgentModel& a) {
  AgentOcpSettings st;
  st.Q = Eigen::VectorXd::Constant(2 * a.m(), 0.5);
  st.P = st.Q;
  st.R = Eigen::VectorXd::Constant(a.m(), 0.5);
  st.u_max = Eigen::VectorXd::Constant(a.m(), 10.0);
  st.threads = 1;
  return st;
}
void BM_CoupledDynamicsChunkedJacobian(benchmark::State& st) {
  const CoupledAgentModel a = agentModel(0);
  AgentOcp ocp(a, benchOcpSettings(a));
  const VecX<double> x = state(a);
  const VecT<double> u = VecT<double>::Constant(a.m(), 1.0);
  VecX<double> f;
  MatD fx, fu;
  const InEvaluations ev(st, a.robot);
  for (auto _ : st) {
    ocp.dynamicsJacobian(x, u, f, fx, fu);
    benchmark::DoNotOptimize(fx.data());
  }
}
BENCHMARK(BM_CoupledDynamicsChunkedJacobian);
// f~ and d f~/dx by ceil(nx / N) passes of a forward-mode scalar (coupled_jacobian.hpp), d f~/du
// in closed form: the paper agent (Arg 0, nx = 8) and the aerial manipulator (Arg 1, nx = 18).
// S = ADC: Eigen's AutoDiffScalar with kChunk = 2 directions (the old path); S = Dual<8>: the
// eager dual numbers of common/dual.hpp, which AgentOcp uses. Only these two: each scalar
// instantiates the whole model again (minutes of compile time); Dual<2, 4, 9> were measured
// while the choice was made (docs/solvers.md).
template <class S>
void BM_CoupledDynamicsJacobianBy(benchmark::State& st) {
  runJacobian<CoupledAgentDataTpl<S>>(
      st, [](const auto& a, auto& c, const auto& x, const auto& u, auto& f, auto& A, auto& B) {
        coupledDynamicsJacobian(a, c, x, u, f, A, B);
      });
}
BENCHMARK(BM_CoupledDynamicsJacobianBy<ADC>)->Arg(0)->Arg(1);
BENCHMARK(BM_CoupledDynamicsJacobianBy<Dual<8>>)->Arg(0)->Arg(1);
// The same Jacobian with the agent terms' derivatives in closed form (issue 20;
// coupledDynamicsJacobianAnalytic: computeAgentTerms and computeAgentTermsDerivatives once in
// doubles, the object and grasp part in Dual<8>), what AgentOcp uses by default. Compare with
// BM_CoupledDynamicsJacobianBy<Dual<8>> of the same run, or read the ratio off
// BM_CoupledJacobianDual8OverAnalytic.
void BM_CoupledDynamicsJacobianAnalytic(benchmark::State& st) {
  runJacobian<CoupledJacobianWork>(
      st, [](const auto& a, auto& w, const auto& x, const auto& u, auto& f, auto& A, auto& B) {
        coupledDynamicsJacobianAnalytic(a, w, x, u, f, A, B);
      });
}
BENCHMARK(BM_CoupledDynamicsJacobianAnalytic)->Arg(0)->Arg(1);
double threadCpuSeconds() {
  return clockSeconds(EvaluationCostSettings::Clock::kThreadCpu);
}
// Both Jacobians alternately in one loop, each timed on this thread's CPU clock, so that the
// ratio of the two sees the same machine state: counter "ratio" = Dual<8> time / analytic time
// (above 1: the analytic path is faster), "dual8_ns" and "analytic_ns" per Jacobian.
void BM_CoupledJacobianDual8OverAnalytic(benchmark::State& st) {
  const CoupledAgentModel a = agentModel(static_cast<int>(st.range(0)));
  auto c = std::make_unique<CoupledAgentDataTpl<Dual<8>>>(a);
  auto w = std::make_unique<CoupledJacobianWork>(a);
  const VecX<double> x = state(a);
  const VecT<double> u = VecT<double>::Constant(a.m(), 1.0);
  VecX<double> f;
  MatD A, B;
  double t_dual = 0.0, t_analytic = 0.0;
  for (auto _ : st) {
    const double t0 = threadCpuSeconds();
    coupledDynamicsJacobian(a, *c, x, u, f, A, B);
    benchmark::DoNotOptimize(A.data());
    const double t1 = threadCpuSeconds();
    coupledDynamicsJacobianAnalytic(a, *w, x, u, f, A, B);
    benchmark::DoNotOptimize(A.data());
    t_dual += t1 - t0;
    t_analytic += threadCpuSeconds() - t1;
  }
  const auto iters = static_cast<double>(st.iterations());
  st.counters["dual8_ns"] = 1e9 * t_dual / iters;
  st.counters["analytic_ns"] = 1e9 * t_analytic / iters;
  st.counters["ratio"] = t_analytic > 0.0 ? t_dual / t_analytic : 0.0;
}
BENCHMARK(BM_CoupledJacobianDual8OverAnalytic)->Arg(0)->Arg(1);
// one stage's Phi, dPhi/dx and dPhi/du (RK4, four Jacobians of f~)
void BM_StageJacobians(benchmark::State& st) {
  const CoupledAgentModel a = agentModel(0);
  AgentOcp ocp(a, benchOcpSettings(a));
  const VecX<double> x = state(a);
  const VecT<double> u = VecT<double>::Constant(a.m(), 1.0);
  Eigen::MatrixXd A, B;
  const InEvaluations ev(st, a.robot);
  for (auto _ : st) {
    ocp.stageJacobians(x, u, A, B);
    benchmark::DoNotOptimize(A.data());
  }
}
BENCHMARK(BM_StageJacobians);

void BM_TeamStepRK4(benchmark::State& st) {
  const Scenario sc = paperScenario();
  const TeamModel& team = sc.team();
  TeamData d(team);
  Eigen::VectorXd x = teamState(team, sc.q0());
  const Eigen::VectorXd tau = Eigen::VectorXd::Zero(team.nu());
  const InEvaluations ev(st, team.robots[0]);  // the team's three robots are alike
  for (auto _ : st) {
    Eigen::VectorXd y = x;
    teamStepRK4(team, d, y, tau, 1e-3);
    benchmark::DoNotOptimize(y.data());
  }
}
BENCHMARK(BM_TeamStepRK4);

// The plant's test of kept plans (BrakeCheck, docs/transport.md "The plan keeper") on the
// paper's team at rest: every robot pushes the object along +x for four instants, then the team
// brakes to rest (about 2 s: 210 predicted plant steps with every hard constraint checked).
// Compare with BM_TeamStepRK4 of the same run (one plant step is 10 of those).
void BM_BrakeCheck(benchmark::State& st) {
  const Scenario sc = paperScenario();
  const int N = sc.team().agents();
  const Eigen::VectorXd x = teamState(sc.team(), sc.q0());
  std::vector<VecT<double>> u(static_cast<std::size_t>(N));
  std::vector<PlantFallback> side;
  for (int i = 0; i < N; ++i) {
    const auto ui = static_cast<std::size_t>(i);
    CoupledAgentData d(sc.agents()[ui]);
    const int n = sc.team().robots[ui].nq();
    computeCoupledTerms(sc.agents()[ui], d, x.segment(sc.team().stateOffset(i), n),
                        x.segment(sc.team().stateOffset(i) + n, n));
    u[ui] = gravityCompensatingInput(d);
    side.emplace_back(sc, i);
    VecT<double> push = u[ui];
    push(0) += 4.0;
    side.back().keep(0, std::vector<VecT<double>>(4, push));
  }
  BrakeCheck check(sc);
  for (auto _ : st) benchmark::DoNotOptimize(check.plansThenBrakeHold(0, x, u, side));
  st.counters["plant_steps"] =
      (check.planInstants() * sc.dt() + check.brakeSeconds()) / sc.plant_dt();
}
BENCHMARK(BM_BrakeCheck)->Unit(benchmark::kMillisecond);

// signed distance of the clearance pairs of the paper's start: every agent volume and the object
// against the obstacle, and every pair of volumes of different agents (time per pair);
// Arg(1): one overlapping pair (the multi-start path)
void BM_EllipsoidDistance(benchmark::State& st) {
  const Scenario sc = paperScenario();
  const TeamModel& team = sc.team();
  std::vector<std::pair<WorldEllipsoid<double>, WorldEllipsoid<double>>> pairs;
  const WorldEllipsoid<double> obstacle = toWorld<double>(sc.obstacles().at(0));
  std::vector<std::vector<WorldEllipsoid<double>>> vols;
  for (std::size_t i = 0; i < team.robots.size(); ++i) {
    RobotData d(team.robots[i]);
    forwardKinematics(team.robots[i], d, sc.q0()[i]);
    std::array<WorldEllipsoid<double>, kMaxVolumes> v;
    const int n = agentVolumes(team.robots[i], d, v);
    vols.emplace_back(v.begin(), v.begin() + n);
    for (int k = 0; k < n; ++k) pairs.emplace_back(v[static_cast<std::size_t>(k)], obstacle);
  }
  for (std::size_t a = 0; a < vols.size(); ++a)
    for (std::size_t b = a + 1; b < vols.size(); ++b)
      for (const auto& va : vols[a])
        for (const auto& vb : vols[b]) pairs.emplace_back(va, vb);
  if (st.range(0) == 1) {
    WorldEllipsoid<double> c = obstacle;
    c.c += Eigen::Vector3d(0.2, 0.1, 0.0);
    pairs.assign(1, {obstacle, c});
  }
  for (auto _ : st)
    for (const auto& [a, b] : pairs) benchmark::DoNotOptimize(ellipsoidSignedDistance(a, b));
  st.SetItemsProcessed(st.iterations() * static_cast<std::int64_t>(pairs.size()));
  st.counters["pairs"] = static_cast<double>(pairs.size());
}
BENCHMARK(BM_EllipsoidDistance)->Arg(0)->Arg(1);

// lambda* of the separation sigma (the maximizer of F) on the same pairs (time per pair)
void BM_EllipsoidSeparationLambda(benchmark::State& st) {
  const Scenario sc = paperScenario();
  const TeamModel& team = sc.team();
  const WorldEllipsoid<double> obstacle = toWorld<double>(sc.obstacles().at(0));
  std::vector<WorldEllipsoid<double>> all;
  for (std::size_t i = 0; i < team.robots.size(); ++i) {
    RobotData d(team.robots[i]);
    forwardKinematics(team.robots[i], d, sc.q0()[i]);
    std::array<WorldEllipsoid<double>, kMaxVolumes> v;
    const int n = agentVolumes(team.robots[i], d, v);
    all.insert(all.end(), v.begin(), v.begin() + n);
  }
  std::vector<std::pair<WorldEllipsoid<double>, WorldEllipsoid<double>>> pairs;
  for (std::size_t a = 0; a < all.size(); ++a) {
    pairs.emplace_back(all[a], obstacle);
    for (std::size_t b = a + 1; b < all.size(); ++b) pairs.emplace_back(all[a], all[b]);
  }
  for (auto _ : st)
    for (const auto& [a, b] : pairs)
      benchmark::DoNotOptimize(ellipsoidSeparationLambda(b.c - a.c, a.Sigma, b.Sigma));
  st.SetItemsProcessed(st.iterations() * static_cast<std::int64_t>(pairs.size()));
  st.counters["pairs"] = static_cast<double>(pairs.size());
}
BENCHMARK(BM_EllipsoidSeparationLambda);

}  // namespace
}  // namespace cotrans
