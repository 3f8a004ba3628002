// A process-wide pool of worker threads for the data-parallel parts of one evaluation (the
// stages of a multiple-shooting linearization): parallelFor(count, fn) runs fn(index, worker)
// for index in [0, count) on the calling thread (worker 0) and the pool's workers (1..), and
// returns when every index is done. No allocation per call; the tasks must write to disjoint
// outputs, so results do not depend on the schedule.
#pragma once

#include <algorithm>
#include <cstddef>

namespace cotrans {

class WorkerPool {
 public:
  /// The shared pool, with `hardwareThreads() - 1` workers (at most 7), started on first use.
  static WorkerPool& instance();
  /// Threads taking part in a call: the workers plus the caller.
  int threads() const { return workers_ + 1; }
  /// Runs fn(index, thread) for every index in [0, count) on at most `max_threads` threads
  /// (the caller is thread 0). Calls from several threads at once are serialized.
  template <class Fn>
  void parallelFor(int count, int max_threads, Fn& fn) {
    run(count, max_threads, &WorkerPool::trampoline<Fn>, &fn);
  }
  ~WorkerPool();
  WorkerPool(const WorkerPool&) = delete;
  WorkerPool& operator=(const WorkerPool&) = delete;

 private:
  explicit WorkerPool(int workers);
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
