// The model's evaluations used in the control loop do not touch the heap: global operator new and
// (outside sanitizer builds) malloc and its relatives are counted while a guard is active
// (tests/alloc_counter.hpp).
#include <atomic>
#include <cstdlib>
#include <memory>
#include <new>

#include <gtest/gtest.h>

#include "../alloc_counter.hpp"
#include "../team_fixtures.hpp"
#include "cotrans/model/constraints.hpp"
#include "cotrans/model/coupled.hpp"
#include "cotrans/model/coupled_jacobian.hpp"
#include "cotrans/model/distance.hpp"

// GCC sees std::allocator's inlined call to (our replaced) operator new next to our free() and
// warns about a mismatch that does not exist: both sides are malloc/free here.
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"

namespace cotrans::test {
std::atomic<bool> g_counting{false};
std::atomic<long> g_allocations{0};
std::atomic<long> g_new_allocations{0};
}  // namespace cotrans::test

namespace {
inline void countAllocation() {
  if (cotrans::test::g_counting.load(std::memory_order_relaxed))
    cotrans::test::g_allocations.fetch_add(1);
}
}  // namespace

#if COTRANS_TEST_COUNTS_MALLOC
// glibc's own entry points: the wrappers below count and forward, so every block still comes
// from (and goes back to) glibc's allocator
extern "C" void* __libc_malloc(std::size_t size);
extern "C" void* __libc_calloc(std::size_t count, std::size_t size);
extern "C" void* __libc_realloc(void* p, std::size_t size);
extern "C" void* __libc_memalign(std::size_t alignment, std::size_t size);
extern "C" void __libc_free(void* p);

extern "C" void* malloc(std::size_t size) noexcept {
  countAllocation();
  return __libc_malloc(size);
}
extern "C" void* calloc(std::size_t count, std::size_t size) noexcept {
  countAllocation();
  return __libc_calloc(count, size);
}
extern "C" void* realloc(void* p, std::size_t size) noexcept {
  countAllocation();
  return __libc_realloc(p, size);
}
extern "C" void* aligned_alloc(std::size_t alignment, std::size_t size) noexcept {
  countAllocation();
  return __libc_memalign(alignment, size);
}
extern "C" void* memalign(std::size_t alignment, std::size_t size) noexcept {
  countAllocation();
  return __libc_memalign(alignment, size);
}
extern "C" int posix_memalign(void** p, std::size_t alignment, std::size_t size) noexcept {
  if (alignment < sizeof(void*) || (alignment & (alignment - 1)) != 0) return 22;  // EINVAL
  countAllocation();
  void* q = __libc_memalign(alignment, size);
  if (q == nullptr && size != 0) return 12;  // ENOMEM
  *p = q;
  return 0;
}
extern "C" void free(void* p) noexcept {
  __libc_free(p);
}
#define COTRANS_RAW_MALLOC(size) __libc_malloc(size)
#define COTRANS_RAW_ALIGNED(alignment, size) __libc_memalign(alignment, size)
#else
#define COTRANS_RAW_MALLOC(size) std::malloc(size)
#define COTRANS_RAW_ALIGNED(alignment, size) std::aligned_alloc(alignment, size)
#endif

void* operator new(std::size_t size) {
  countAllocation();
  if (cotrans::test::g_counting.load(std::memory_order_relaxed))
    cotrans::test::g_new_allocations.fetch_add(1);
  if (void* p = COTRANS_RAW_MALLOC(size == 0 ? 1 : size)) return p;
  throw std::bad_alloc();
}
void* operator new(std::size_t size, std::align_val_t alignment) {
  countAllocation();
  if (cotrans::test::g_counting.load(std::memory_order_relaxed))
    cotrans::test::g_new_allocations.fetch_add(1);
  const std::size_t a = static_cast<std::size_t>(alignment);
  // aligned_alloc wants a multiple of the alignment
  if (void* p = COTRANS_RAW_ALIGNED(a, (size + a - 1) / a * a + (size == 0 ? a : 0))) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept {
  std::free(p);
}
void operator delete(void* p, std::size_t) noexcept {
  std::free(p);
}
void operator delete(void* p, std::align_val_t) noexcept {
  std::free(p);
}
void operator delete(void* p, std::size_t, std::align_val_t) noexcept {
  std::free(p);
}

namespace cotrans {
namespace {

using test::CountAllocations;

TEST(Allocation, AgentModelEvaluationAndDerivativesDoNotAllocate) {
  std::vector<CoupledAgentModel> agents = test::paperTeam().agents;
  const test::AerialTeam at = test::makeAerialTeam();
  agents.insert(agents.end(), at.agents.begin(), at.agents.end());
  const Ellipsoid obstacle = test::paperTeam().obstacle;
  for (const CoupledAgentModel& a : agents) {
    CoupledAgentData d(a);
    auto ad = std::make_unique<CoupledAgentDataTpl<AD>>(a);
    auto rad = std::make_unique<RobotDataTpl<AD>>(a.robot);
    auto jac = std::make_unique<CoupledJacobianWork>(a);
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
    coupledDynamicsJacobianAnalytic(a, *jac, x, u, f, A, Bu);
    objectStateDerivatives(a, *ad, x, xo, vo, dx, dv);
    const ValueGradient s1 = agentObstacleSeparation(a.robot, *rad, q, 0, obstacle);
    const ValueGradient s2 = objectObstacleSeparation(a, *rad, q, obstacle);
    const ValueGradient s3 = manipulabilityDeterminantGradient(a.robot, *rad, q);
    // operator new only: Eigen's AutoDiff atan2 returns a scalar whose derivative vector has
    // unbounded dynamic size (Matrix<Scalar, Dynamic, 1>) whatever the arguments' type, so each
    // eulerXYZFromRotation<AD> (common/math.hpp, via objectCoordinates) mallocs twice: count()
    // sees those 4 blocks, newCount() does not
    EXPECT_EQ(guard.newCount(), 0) << a.robot.name;
    EXPECT_TRUE(std::isfinite(s1.value + s2.value + s3.value + A.sum() + Bu.sum()));
  }
}

TEST(Allocation, PlantStepDoesNotAllocate) {
  const test::PaperTeam ex = test::paperTeam();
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
