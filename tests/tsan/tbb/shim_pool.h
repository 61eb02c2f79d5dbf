#pragma once
// The ThreadSanitizer build's stand-in for the part of TBB umbra uses (make tsan; tests/tsan/README.md). Debian's
// TBB is not instrumented: TSan cannot see the synchronisation inside it and reports races in every parallel_for
// (task objects handed between threads through atomics it never saw). Here the same calls run on std::threads
// that meet through a mutex and condition variables, which TSan follows: what remains reported is umbra's.
// Chunks are taken in any order by the caller and the workers, as TBB's are, so races still show.
#include <algorithm>
#include <atomic>
#include <condition_variable>
#include <cstddef>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

namespace tbb::shim {

class Pool {
 public:
  static Pool& instance() {
    static Pool pool;
    return pool;
  }
  // Runs task(i) for i in [0, count) on the workers and the caller; returns when all are done. A call from
  // inside a task runs its tasks on that thread (no nested parallelism, no deadlock).
  void run(std::size_t count, const std::function<void(std::size_t)>& task) {
    if (count == 0) return;
    if (inside() || count == 1 || limit() <= 1) {
      for (std::size_t i = 0; i < count; ++i) task(i);
      return;
    }
    std::unique_lock<std::mutex> lock(mutex_);
    idle_.wait(lock, [&] { return !job_; });  // one job at a time (calls from several outer threads queue)
    job_ = &task;
    count_ = count;
    next_ = 0;
    running_ = 0;
    ++generation_;
    published_.store(generation_, std::memory_order_release);
    wake_.notify_all();
    lock.unlock();
    work();
    lock.lock();
    done_.wait(lock, [&] { return next_ >= count_ && running_ == 0; });
    job_ = nullptr;
    idle_.notify_all();
  }
  static std::size_t& limit() {
    static std::size_t n = std::max(2u, std::thread::hardware_concurrency());
    return n;
  }

 private:
  Pool() {
    for (std::size_t i = 0; i + 1 < std::max<std::size_t>(2, std::thread::hardware_concurrency()); ++i)
      threads_.emplace_back([this] { loop(); });
  }
  ~Pool() {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      stop_ = true;
    }
    published_.store(~std::size_t(0), std::memory_order_release);
    wake_.notify_all();
    for (auto& t : threads_) t.join();
  }
  static bool& inside() {
    thread_local bool flag = false;
    return flag;
  }
  // Takes the job's tasks one at a time under the lock until none is left.
  void work() {
    std::unique_lock<std::mutex> lock(mutex_);
    while (job_ && next_ < count_) {
      const std::size_t i = next_++;
      const auto* task = job_;
      ++running_;
      lock.unlock();
      inside() = true;
      (*task)(i);
      inside() = false;
      lock.lock();
      --running_;
    }
    done_.notify_all();
  }
  // A worker spins a while on the published generation before it sleeps, as TBB's do: a job of small pieces
  // would otherwise be done by the caller alone before a sleeping worker wakes, and its races never meet.
  void loop() {
    std::size_t seen = 0;
    for (;;) {
      for (int spin = 0; spin < 20000 && published_.load(std::memory_order_acquire) == seen; ++spin)
        std::this_thread::yield();
      std::unique_lock<std::mutex> lock(mutex_);
      wake_.wait(lock, [&] { return stop_ || (job_ && generation_ != seen); });
      if (stop_) return;
      seen = generation_;
      lock.unlock();
      work();
    }
  }

  std::mutex mutex_;
  std::condition_variable wake_, done_, idle_;
  const std::function<void(std::size_t)>* job_ = nullptr;
  std::size_t count_ = 0, next_ = 0, running_ = 0, generation_ = 0;
  std::atomic<std::size_t> published_{0};  // generation_, for the spinning workers
  bool stop_ = false;
  std::vector<std::thread> threads_;
};

// How many pieces a range of `size` is cut into: about 4 per thread, none smaller than `grain`.
inline std::size_t pieces(std::size_t size, std::size_t grain) {
  const std::size_t wanted = 4 * Pool::limit();
  const std::size_t piece = std::max<std::size_t>(std::max<std::size_t>(grain, 1), (size + wanted - 1) / wanted);
  return (size + piece - 1) / piece;
}

}  // namespace tbb::shim
