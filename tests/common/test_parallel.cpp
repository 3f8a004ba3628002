#include "cotrans/common/parallel.hpp"

#include <atomic>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

namespace cotrans {
namespace {

// every index runs exactly once, on a thread id below the cap, for any count and cap
TEST(WorkerPool, RunsEveryIndexOnceOnAtMostTheRequestedThreads) {
  WorkerPool& pool = WorkerPool::instance();
  ASSERT_GE(pool.threads(), 1);
  for (int cap : {1, 2, 8})
    for (int count : {0, 1, 2, 3, 17, 200}) {
      std::vector<std::atomic<int>> hits(static_cast<std::size_t>(count));
      std::atomic<int> bad_thread{0};
      auto fn = [&](int i, int thread) {
        hits[static_cast<std::size_t>(i)].fetch_add(1);
        if (thread < 0 || thread >= std::min(cap, pool.threads())) bad_thread.fetch_add(1);
      };
      pool.parallelFor(count, cap, fn);
      for (int i = 0; i < count; ++i)
        EXPECT_EQ(hits[static_cast<std::size_t>(i)].load(), 1) << "cap " << cap << " i " << i;
      EXPECT_EQ(bad_thread.load(), 0);
    }
}

// callers on several threads at once are serialized, not mixed up
TEST(WorkerPool, ConcurrentCallersEachGetTheirOwnIndices) {
  std::atomic<long> total{0};
  std::vector<std::thread> callers;
  for (int c = 0; c < 3; ++c)
    callers.emplace_back([&] {
      for (int rep = 0; rep < 50; ++rep) {
        std::atomic<int> sum{0};
        auto fn = [&](int i, int) { sum.fetch_add(i); };
        WorkerPool::instance().parallelFor(10, 2, fn);
        total.fetch_add(sum.load());
      }
    });
  for (std::thread& t : callers) t.join();
  EXPECT_EQ(total.load(), 3L * 50L * 45L);
}

}  // namespace
}  // namespace cotrans
