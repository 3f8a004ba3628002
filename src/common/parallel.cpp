#include "cotrans/common/parallel.hpp"

#include <atomic>
#include <condition_variable>
#include <mutex>
#include <thread>
#include <vector>

namespace cotrans {

struct WorkerPool::Impl {
  std::mutex call_mutex;  // one parallelFor at a time
  std::mutex m;
  std::condition_variable wake, done;
  std::vector<std::thread> threads;
  // the current call
  Call call = nullptr;
  void* ctx = nullptr;
  int count = 0;
  int active_workers = 0;  // workers taking part in the current call
  std::atomic<int> next{0};
  int running = 0;  // workers still inside the current call
  unsigned long generation = 0;
  bool stop = false;

  void work(int thread) {
    for (;;) {
      const int i = next.fetch_add(1, std::memory_order_relaxed);
      if (i >= count) return;
      call(ctx, i, thread);
    }
  }

  void loop(int id) {
    unsigned long seen = 0;
    for (;;) {
      {
        std::unique_lock<std::mutex> lk(m);
        wake.wait(lk, [&] { return stop || generation != seen; });
        if (stop) return;
        seen = generation;
        if (id > active_workers) continue;
      }
      work(id);
      std::lock_guard<std::mutex> lk(m);
      if (--running == 0) done.notify_one();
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
  for (int id = 1; id <= workers_; ++id)
    impl_->threads.emplace_back([this, id] { impl_->loop(id); });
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
  const int helpers = std::min({workers_, std::max(max_threads, 1) - 1, count - 1});
  if (helpers <= 0) {
    for (int i = 0; i < count; ++i) call(ctx, i, 0);
    return;
  }
  std::lock_guard<std::mutex> serial(impl_->call_mutex);
  {
    std::lock_guard<std::mutex> lk(impl_->m);
    impl_->call = call;
    impl_->ctx = ctx;
    impl_->count = count;
    impl_->active_workers = helpers;
    impl_->running = helpers;
    impl_->next.store(0, std::memory_order_relaxed);
    ++impl_->generation;
  }
  impl_->wake.notify_all();
  impl_->work(0);
  std::unique_lock<std::mutex> lk(impl_->m);
  impl_->done.wait(lk, [&] { return impl_->running == 0; });
}

}  // namespace cotrans
