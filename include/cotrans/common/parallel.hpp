// A process-wide pool of worker threads for two kinds of work:
// - the data-parallel parts of one evaluation (the stages of a multiple-shooting linearization):
//   parallelFor(count, fn) runs fn(index, thread) for index in [0, count) on the calling thread
//   (thread 0) and the workers that join it (1..), and returns when every index is done;
// - background tasks (the preparation of the next real-time iteration while the rest of the
//   loop runs): submit(task) queues it, wait(task) returns once it is done, and runs it on the
//   calling thread if no worker has started it, so that waiting never depends on a busy worker.
// A parallelFor call has priority over queued background tasks; a worker running a background
// task joins a call only when its task is done, and the caller never waits for a worker that has
// not joined (it runs the indices itself). Idle workers spin for a short while before they
// sleep, because waking a sleeping thread costs tens of microseconds on virtual machines.
// No allocation per call or per task; the tasks must write to disjoint outputs, so results do
// not depend on the schedule.
#pragma once

#include <algorithm>
#include <atomic>
#include <cstddef>

namespace cotrans {

class WorkerPool;

/// A unit of background work, owned by its submitter (which keeps it alive until wait returns).
class BackgroundTask {
 public:
  using Fn = void (*)(void*);
  BackgroundTask() = default;
  BackgroundTask(Fn fn, void* ctx) : fn_(fn), ctx_(ctx) {}
  BackgroundTask(const BackgroundTask&) = delete;
  BackgroundTask& operator=(const BackgroundTask&) = delete;
  void set(Fn fn, void* ctx) {
    fn_ = fn;
    ctx_ = ctx;
  }
  /// Submitted and not yet waited for.
  bool pending() const { return state_.load(std::memory_order_acquire) != kIdle; }

 private:
  friend class WorkerPool;
  enum State : int { kIdle = 0, kQueued, kRunning, kDone };
  Fn fn_ = nullptr;
  void* ctx_ = nullptr;
  std::atomic<int> state_{kIdle};
  BackgroundTask* next_ = nullptr;  // the pool's queue (guarded by its mutex)
};

class WorkerPool {
 public:
  /// The shared pool, with `hardwareThreads() - 1` workers (at most 7), started on first use.
  static WorkerPool& instance();
  /// A pool of its own (tests); workers = 0 runs everything on the calling thread.
  explicit WorkerPool(int workers);
  /// Threads taking part in a call: the workers plus the caller.
  int threads() const { return workers_ + 1; }
  /// Runs fn(index, thread) for every index in [0, count) on at most `max_threads` threads
  /// (the caller is thread 0, thread < max_threads). Calls from several threads at once are
  /// serialized.
  template <class Fn>
  void parallelFor(int count, int max_threads, Fn& fn) {
    run(count, max_threads, &WorkerPool::trampoline<Fn>, &fn);
  }
  /// Queues the task for a worker (runs it at once when the pool has no workers). The task
  /// must not be pending.
  void submit(BackgroundTask& task);
  /// Returns when the task is done: runs it here if no worker has taken it, else waits. A task
  /// that is not pending returns at once. Afterwards the task can be submitted again.
  void wait(BackgroundTask& task);
  ~WorkerPool();
  WorkerPool(const WorkerPool&) = delete;
  WorkerPool& operator=(const WorkerPool&) = delete;

 private:
  using Call = void (*)(void*, int, int);
  template <class Fn>
  static void trampoline(void* ctx, int index, int thread) {
    (*static_cast<Fn*>(ctx))(index, thread);
  }
  void run(int count, int max_threads, Call call, void* ctx);
  struct Impl;
  Impl* impl_;
  int workers_ = 0;
};

/// Hardware threads of this machine (at least 1).
int hardwareThreads();

}  // namespace cotrans
