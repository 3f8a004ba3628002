#include "cotrans/common/parallel.hpp"

#include <atomic>
#include <chrono>
#include <stdexcept>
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

struct Counter {
  std::atomic<int> runs{0};
  std::atomic<bool> started{false};
  std::thread::id ran_on;
  std::atomic<bool>* hold = nullptr;  // the task waits while *hold is true
  static void run(void* ctx) {
    auto& c = *static_cast<Counter*>(ctx);
    c.started.store(true);
    if (c.hold != nullptr)
      while (c.hold->load()) std::this_thread::yield();
    c.ran_on = std::this_thread::get_id();
    c.runs.fetch_add(1);
  }
};

// every submitted task runs exactly once, and is done when wait returns; a task can be
// submitted again after its wait, not before
TEST(WorkerPool, BackgroundTasksRunOnceAndAreDoneWhenWaitReturns) {
  WorkerPool& pool = WorkerPool::instance();
  for (int round = 0; round < 20; ++round) {
    std::vector<Counter> c(7);
    std::vector<BackgroundTask> t(7);
    for (std::size_t i = 0; i < t.size(); ++i) {
      t[i].set(&Counter::run, &c[i]);
      pool.submit(t[i]);
      EXPECT_TRUE(t[i].pending());
    }
    EXPECT_THROW(pool.submit(t[0]), std::logic_error);
    for (std::size_t i = 0; i < t.size(); ++i) {
      pool.wait(t[i]);
      EXPECT_FALSE(t[i].pending());
      EXPECT_EQ(c[i].runs.load(), 1) << i;
    }
    pool.submit(t[0]);
    pool.wait(t[0]);
    EXPECT_EQ(c[0].runs.load(), 2);
    pool.wait(t[0]);  // not pending: returns at once
    EXPECT_EQ(c[0].runs.load(), 2);
  }
}

// without workers, a task runs on the thread that waits for it
TEST(WorkerPool, WaitRunsATaskNoWorkerHasTaken) {
  WorkerPool pool(0);
  EXPECT_EQ(pool.threads(), 1);
  Counter c;
  BackgroundTask t(&Counter::run, &c);
  pool.submit(t);
  EXPECT_EQ(c.runs.load(), 0);
  pool.wait(t);
  EXPECT_EQ(c.runs.load(), 1);
  EXPECT_EQ(c.ran_on, std::this_thread::get_id());
  int sum = 0;
  auto fn = [&](int i, int thread) { sum += i + 100 * thread; };
  pool.parallelFor(5, 4, fn);
  EXPECT_EQ(sum, 10);
}

// a parallelFor call never waits for a worker that is busy with a background task: with the only
// worker held inside one, the call completes on the calling thread alone
TEST(WorkerPool, ParallelForDoesNotWaitForAWorkerBusyWithABackgroundTask) {
  WorkerPool pool(1);
  std::atomic<bool> hold{true};
  Counter c;
  c.hold = &hold;
  BackgroundTask t(&Counter::run, &c);
  pool.submit(t);
  // the worker takes the task (else wait() would run it here)
  const auto t0 = std::chrono::steady_clock::now();
  while (!c.started.load() && std::chrono::steady_clock::now() - t0 < std::chrono::seconds(10))
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  ASSERT_TRUE(c.started.load());
  std::vector<int> thread_of(50, -1);
  auto fn = [&](int i, int thread) { thread_of[static_cast<std::size_t>(i)] = thread; };
  for (int rep = 0; rep < 10; ++rep) pool.parallelFor(50, 2, fn);
  for (int th : thread_of) EXPECT_EQ(th, 0);
  EXPECT_EQ(c.runs.load(), 0);  // still held
  hold.store(false);
  pool.wait(t);
  EXPECT_EQ(c.runs.load(), 1);
  EXPECT_NE(c.ran_on, std::this_thread::get_id());
}

}  // namespace
}  // namespace cotrans
