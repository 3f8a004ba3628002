// Cost of one evaluation of the model terms the controllers and the plant call, for the paper's
// example agent (n = 4, m = 4) and the aerial manipulator (n = 9, m = 6).
#include <memory>

#include <benchmark/benchmark.h>

#include "cotrans/model/coupled.hpp"
#include "cotrans/model/paper_example.hpp"
#include "cotrans/model/team.hpp"

namespace cotrans {
namespace {

CoupledAgentModel agentModel(int which) {
  if (which == 0) return makePaperExample().agents[0];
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
  for (auto _ : st) {
    coupledDynamics(a, d, x, u);
    benchmark::DoNotOptimize(d.xdot.data());
  }
}
BENCHMARK(BM_CoupledDynamics)->Arg(0)->Arg(1);

void BM_CoupledDynamicsDerivatives(benchmark::State& st) {
  const CoupledAgentModel a = agentModel(static_cast<int>(st.range(0)));
  auto ad = std::make_unique<CoupledAgentDataTpl<AD>>(a);
  const VecX<double> x = state(a);
  const VecT<double> u = VecT<double>::Constant(a.m(), 1.0);
  VecX<double> f;
  MatD A, B;
  for (auto _ : st) {
    coupledDynamicsDerivatives(a, *ad, x, u, f, A, B);
    benchmark::DoNotOptimize(A.data());
  }
}
BENCHMARK(BM_CoupledDynamicsDerivatives)->Arg(0)->Arg(1);

void BM_TeamStepRK4(benchmark::State& st) {
  const PaperExample ex = makePaperExample();
  TeamData d(ex.team);
  Eigen::VectorXd x = teamState(ex.team, ex.q_start);
  const Eigen::VectorXd tau = Eigen::VectorXd::Zero(ex.team.nu());
  for (auto _ : st) {
    Eigen::VectorXd y = x;
    teamStepRK4(ex.team, d, y, tau, 1e-3);
    benchmark::DoNotOptimize(y.data());
  }
}
BENCHMARK(BM_TeamStepRK4);

}  // namespace
}  // namespace cotrans
