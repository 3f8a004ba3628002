// The model's evaluations used in the control loop do not touch the heap: global operator new is
// counted while a guard is active.
#include <atomic>
#include <cstdlib>
#include <memory>
#include <new>

#include <gtest/gtest.h>

#include "../team_fixtures.hpp"
#include "cotrans/model/constraints.hpp"
#include "cotrans/model/coupled.hpp"
#include "cotrans/model/distance.hpp"

// GCC sees std::allocator's inlined call to (our replaced) operator new next to our free() and
// warns about a mismatch that does not exist: both sides are malloc/free here.
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"

namespace {
std::atomic<bool> g_counting{false};
std::atomic<long> g_allocations{0};
}  // namespace

void* operator new(std::size_t size) {
  if (g_counting.load(std::memory_order_relaxed)) g_allocations.fetch_add(1);
  if (void* p = std::malloc(size == 0 ? 1 : size)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept {
  std::free(p);
}
void operator delete(void* p, std::size_t) noexcept {
  std::free(p);
}

namespace cotrans {
namespace {

class CountAllocations {
 public:
  CountAllocations() {
    g_allocations = 0;
    g_counting = true;
  }
  ~CountAllocations() { g_counting = false; }
  long count() const { return g_allocations.load(); }
};

TEST(Allocation, AgentModelEvaluationAndDerivativesDoNotAllocate) {
  std::vector<CoupledAgentModel> agents = makePaperExample().agents;
  const test::AerialTeam at = test::makeAerialTeam();
  agents.insert(agents.end(), at.agents.begin(), at.agents.end());
  const Ellipsoid obstacle = makePaperExample().obstacle;
  for (const CoupledAgentModel& a : agents) {
    CoupledAgentData d(a);
    auto ad = std::make_unique<CoupledAgentDataTpl<AD>>(a);
    auto rad = std::make_unique<RobotDataTpl<AD>>(a.robot);
    VecX<double> x = VecX<double>::Constant(a.nx(), 0.2);
    x(a.nq() == 4 ? 2 : 7) = 0.7;
    const VecT<double> u = VecT<double>::Constant(a.m(), 1.0);
    VecX<double> f;
    MatD A, Bu, dx, dv;
    VecT<double> xo, vo;
    const VecJ<double> q = x.head(a.nq());
    CountAllocations guard;
    coupledDynamics(a, d, x, u);
    coupledDynamicsDerivatives(a, *ad, x, u, f, A, Bu);
    objectStateDerivatives(a, *ad, x, xo, vo, dx, dv);
    const ValueGradient s1 = agentObstacleSeparation(a.robot, *rad, q, 0, obstacle);
    const ValueGradient s2 = objectObstacleSeparation(a, *rad, q, obstacle);
    const ValueGradient s3 = manipulabilityDeterminantGradient(a.robot, *rad, q);
    EXPECT_EQ(guard.count(), 0) << a.robot.name;
    EXPECT_TRUE(std::isfinite(s1.value + s2.value + s3.value + A.sum() + Bu.sum()));
  }
}

TEST(Allocation, PlantStepDoesNotAllocate) {
  const PaperExample ex = makePaperExample();
  TeamData d(ex.team);
  Eigen::VectorXd x = teamState(ex.team, ex.q_start);
  const Eigen::VectorXd tau = Eigen::VectorXd::Zero(ex.team.nu());
  teamStepRK4(ex.team, d, x, tau, 1e-3);  // warm-up
  CountAllocations guard;
  for (int s = 0; s < 10; ++s) teamStepRK4(ex.team, d, x, tau, 1e-3);
  EXPECT_EQ(guard.count(), 0);
}

// the clearance measured at every plant step: disjoint, touching and overlapping pairs
TEST(Allocation, EllipsoidDistanceDoesNotAllocate) {
  WorldEllipsoid<double> a, b, c;
  a.c = Eigen::Vector3d::Zero();
  a.Sigma = Eigen::Vector3d(1.0, 0.0025, 0.5).asDiagonal();
  b.c = Eigen::Vector3d(0.3, 2.0, 0.1);
  b.Sigma = Eigen::Matrix3d::Identity() * 0.2;
  c.c = Eigen::Vector3d(0.2, 0.05, 0.0);
  c.Sigma = b.Sigma;
  CountAllocations guard;
  const double d1 = ellipsoidSignedDistance(a, b), d2 = ellipsoidSignedDistance(a, c);
  EXPECT_EQ(guard.count(), 0);
  EXPECT_GT(d1, 0.0);
  EXPECT_LT(d2, 0.0);
}

}  // namespace
}  // namespace cotrans
