#include "cotrans/common/parallel.hpp"

#include <chrono>
#include <condition_variable>
#include <mutex>
#include <stdexcept>
#include <thread>
#include <vector>

namespace cotrans {

namespace {

inline void cpuRelax() {
#if defined(__x86_64__) || defined(__i386__)
  __builtin_ia32_pause();
#endif
}

// How long an idle worker, or a thread waiting for workers, polls before it sleeps.
constexpr std::chrono::microseconds kSpin{100};

// Polls `ready` for kSpin; true as soon as it holds.
template <class Ready>
bool spinFor(Ready ready) {
  const auto end = std::chrono::steady_clock::now() + kSpin;
  for (;;) {
    for (int i = 0; i < 64; ++i) {
      if (ready()) return true;
      cpuRelax();
    }
    if (std::chrono::steady_clock::now() >= end) return ready();
  }
}

}  // namespace

struct WorkerPool::Impl {
  std::mutex call_mutex;  // one parallelFor at a time
  std::mutex m;
  std::condition_variable wake;  // sleeping workers
  std::condition_variable done;  // threads waiting for a call's workers or for a task
  std::vector<std::thread> threads;
  // the current parallelFor call (written under m while no worker takes part in it)
  Call call = nullptr;
  void* ctx = nullptr;
  int count = 0;
  int max_join = 0;  // workers that may join it
  int joined = 0;
  std::atomic<bool> open{false};
  std::atomic<unsigned long> seq{0};  // calls so far
  std::atomic<int> next{0};
  std::atomic<int> running{0};  // joined workers still inside the call
  // background tasks, first in first out (guarded by m)
  BackgroundTask* head = nullptr;
  BackgroundTask* tail = nullptr;
  std::atomic<int> queued{0};
  int sleepers = 0;                  // guarded by m
  std::atomic<int> done_waiters{0};  // threads blocked on `done`
  bool stop = false;

  void work(Call c, void* x, int n, int thread) {
    for (;;) {
      const int i = next.fetch_add(1, std::memory_order_relaxed);
      if (i >= n) return;
      c(x, i, thread);
    }
  }

  void notifyDone() {
    if (done_waiters.load() > 0) {
      std::lock_guard<std::mutex> lk(m);
      done.notify_all();
    }
  }

  // the queue's first task, marked running (m held)
  BackgroundTask* pop() {
    BackgroundTask* t = head;
    if (t == nullptr) return nullptr;
    head = t->next_;
    if (head == nullptr) tail = nullptr;
    t->next_ = nullptr;
    queued.fetch_sub(1, std::memory_order_relaxed);
    t->state_.store(BackgroundTask::kRunning, std::memory_order_relaxed);
    return t;
  }

  // removes a queued task (m held); false if it is not in the queue
  bool remove(BackgroundTask* t) {
    BackgroundTask* prev = nullptr;
    for (BackgroundTask* c = head; c != nullptr; prev = c, c = c->next_) {
      if (c != t) continue;
      (prev == nullptr ? head : prev->next_) = c->next_;
      if (tail == c) tail = prev;
      c->next_ = nullptr;
      queued.fetch_sub(1, std::memory_order_relaxed);
      return true;
    }
    return false;
  }

  bool hasWork(unsigned long seen) const {
    return (open.load(std::memory_order_acquire) && seq.load(std::memory_order_acquire) != seen) ||
           queued.load(std::memory_order_acquire) > 0;
  }

  void loop() {
    unsigned long seen = 0;  // the last call this worker looked at
    for (;;) {
      if (open.load(std::memory_order_acquire) && seq.load(std::memory_order_acquire) != seen) {
        std::unique_lock<std::mutex> lk(m);
        if (stop) return;
        if (open.load(std::memory_order_relaxed) && seq.load(std::memory_order_relaxed) != seen) {
          seen = seq.load(std::memory_order_relaxed);
          if (joined < max_join) {
            const int thread = ++joined;
            running.fetch_add(1);
            const Call c = call;
            void* const x = ctx;
            const int n = count;
            lk.unlock();
            work(c, x, n, thread);
            if (running.fetch_sub(1) == 1) notifyDone();
            continue;
          }
        }
      }
      if (queued.load(std::memory_order_acquire) > 0) {
        BackgroundTask* t = nullptr;
        {
          std::lock_guard<std::mutex> lk(m);
          if (stop) return;
          t = pop();
        }
        if (t != nullptr) {
          t->fn_(t->ctx_);
          t->state_.store(BackgroundTask::kDone);
          notifyDone();
          continue;
        }
      }
      if (spinFor([&] { return hasWork(seen); })) continue;
      std::unique_lock<std::mutex> lk(m);
      ++sleepers;
      wake.wait(lk, [&] { return stop || hasWork(seen); });
      --sleepers;
      if (stop) return;
    }
  }
};

int hardwareThreads() {
  const unsigned n = std::thread::hardware_concurrency();
  return n == 0 ? 1 : static_cast<int>(n);
}

WorkerPool& WorkerPool::instance() {
  static WorkerPool pool(std::min(hardwareThreads() - 1, 7));
  return pool;
}

WorkerPool::WorkerPool(int workers) : impl_(new Impl), workers_(std::max(workers, 0)) {
  for (int id = 1; id <= workers_; ++id) impl_->threads.emplace_back([this] { impl_->loop(); });
}

WorkerPool::~WorkerPool() {
  {
    std::lock_guard<std::mutex> lk(impl_->m);
    impl_->stop = true;
  }
  impl_->wake.notify_all();
  for (std::thread& t : impl_->threads) t.join();
  delete impl_;
}

void WorkerPool::run(int count, int max_threads, Call call, void* ctx) {
  if (count <= 0) return;
  Impl& p = *impl_;
  const int helpers = std::min({workers_, std::max(max_threads, 1) - 1, count - 1});
  if (helpers <= 0) {
    for (int i = 0; i < count; ++i) call(ctx, i, 0);
    return;
  }
  std::lock_guard<std::mutex> serial(p.call_mutex);
  {
    std::lock_guard<std::mutex> lk(p.m);
    p.call = call;
    p.ctx = ctx;
    p.count = count;
    p.max_join = helpers;
    p.joined = 0;
    p.next.store(0, std::memory_order_relaxed);
    p.seq.fetch_add(1, std::memory_order_release);
    p.open.store(true, std::memory_order_release);
    if (p.sleepers > 0) p.wake.notify_all();
  }
  p.work(call, ctx, count, 0);
  {
    // no worker joins from here on: the indices are all taken
    std::lock_guard<std::mutex> lk(p.m);
    p.open.store(false, std::memory_order_release);
  }
  if (spinFor([&] { return p.running.load() == 0; })) return;
  std::unique_lock<std::mutex> lk(p.m);
  p.done_waiters.fetch_add(1);
  p.done.wait(lk, [&] { return p.running.load() == 0; });
  p.done_waiters.fetch_sub(1);
}

void WorkerPool::submit(BackgroundTask& task) {
  if (task.pending()) throw std::logic_error("WorkerPool::submit: the task is pending");
  Impl& p = *impl_;
  std::lock_guard<std::mutex> lk(p.m);
  task.next_ = nullptr;
  task.state_.store(BackgroundTask::kQueued, std::memory_order_release);
  (p.tail == nullptr ? p.head : p.tail->next_) = &task;
  p.tail = &task;
  p.queued.fetch_add(1, std::memory_order_release);
  if (p.sleepers > 0) p.wake.notify_one();
}

void WorkerPool::wait(BackgroundTask& task) {
  Impl& p = *impl_;
  if (task.state_.load(std::memory_order_acquire) == BackgroundTask::kIdle) return;
  if (task.state_.load(std::memory_order_acquire) == BackgroundTask::kQueued) {
    std::unique_lock<std::mutex> lk(p.m);
    if (p.remove(&task)) {  // no worker took it: run it here
      lk.unlock();
      task.fn_(task.ctx_);
      task.state_.store(BackgroundTask::kIdle, std::memory_order_release);
      return;
    }
  }
  auto is_done = [&] { return task.state_.load() == BackgroundTask::kDone; };
  if (!spinFor(is_done)) {
    std::unique_lock<std::mutex> lk(p.m);
    p.done_waiters.fetch_add(1);
    p.done.wait(lk, is_done);
    p.done_waiters.fetch_sub(1);
  }
  task.state_.store(BackgroundTask::kIdle, std::memory_order_release);
}

}  // namespace cotrans
