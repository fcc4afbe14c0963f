// heatpose: keypoint heatmaps -> 6D object poses. MIT licence.
/// \file core/thread_pool.hpp
/// A small persistent pool of std::threads for the batch entry points (pipeline/parallel.hpp,
/// heatmap/decode_parallel.hpp), and `ParallelOptions`, how such a batch is split.
/// Starting threads per call costs tens of microseconds each, which is most of the gain on
/// a batch of 8 detections; a pool the caller keeps pays that once. The pool owns nothing
/// but its threads: each job is a loop over [0, n) whose items the caller's thread and the
/// workers take from a shared counter, and the call returns when every item is done.
///
/// One job at a time: a call made while the pool is busy (from another thread, or from inside
/// a job's body) runs serially on the calling thread instead of waiting, so nested or
/// concurrent use can neither deadlock nor change a result. Between jobs a worker spins for
/// a short while (so that back-to-back batches do not pay a wake-up), then sleeps.
#pragma once

#include <algorithm>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstddef>
#include <cstdint>
#include <mutex>
#include <thread>
#include <vector>

namespace heatpose {

class ThreadPool {
 public:
  /// A pool of `threads` threads in all, the caller's among them (so threads - 1 workers are
  /// started); threads <= 0 means std::thread::hardware_concurrency() (1 if unknown).
  explicit ThreadPool(int threads = 0) {
    if (threads <= 0) threads = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
    workers_.reserve(static_cast<std::size_t>(threads - 1));
    for (int id = 1; id < threads; ++id) workers_.emplace_back([this, id] { worker_loop(id); });
  }
  ThreadPool(const ThreadPool&) = delete;
  ThreadPool& operator=(const ThreadPool&) = delete;
  ~ThreadPool() {
    {
      std::lock_guard<std::mutex> lock(mutex_);  // no worker between its check and its wait
      stop_.store(true, std::memory_order_relaxed);
    }
    wake_.notify_all();
    for (std::thread& w : workers_) w.join();
  }

  /// Threads in the pool, the caller's included.
  int size() const { return static_cast<int>(workers_.size()) + 1; }

  /// Calls body(thread, i) once for every i in [0, n) on at most max_threads of the pool's
  /// threads (<= 0: all of them); `thread` in [0, max_threads) names the executing thread
  /// for per-thread scratch memory, 0 being the caller's. body must not throw.
  template <typename Body>
  void parallel_for(std::ptrdiff_t n, int max_threads, const Body& body) {
    const int t =
        static_cast<int>(std::min<std::ptrdiff_t>(max_threads <= 0 ? size() : std::min(max_threads, size()), n));
    std::unique_lock<std::mutex> busy(call_mutex_, std::try_to_lock);
    if (t <= 1 || !busy.owns_lock()) {
      for (std::ptrdiff_t i = 0; i < n; ++i) body(0, i);
      return;
    }
    run(n, t, &ThreadPool::trampoline<Body>, &body);
  }

 private:
  using Trampoline = void (*)(const void* body, int thread, std::ptrdiff_t i);

  template <typename Body>
  static void trampoline(const void* body, int thread, std::ptrdiff_t i) {
    (*static_cast<const Body*>(body))(thread, i);
  }

  static constexpr std::chrono::microseconds kSpin{200};

  void take_items(int thread) {
    for (std::ptrdiff_t i = next_.fetch_add(1, std::memory_order_relaxed); i < n_;
         i = next_.fetch_add(1, std::memory_order_relaxed))
      fn_(body_, thread, i);
  }

  void run(std::ptrdiff_t n, int threads, Trampoline fn, const void* body) {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      fn_ = fn;
      body_ = body;
      n_ = n;
      job_threads_ = threads;
      next_.store(0, std::memory_order_relaxed);
      pending_.store(threads - 1, std::memory_order_relaxed);
      generation_.fetch_add(1, std::memory_order_release);
    }
    wake_.notify_all();
    take_items(0);
    // The job's fields and body live until every participating worker has checked out.
    const auto spin_end = std::chrono::steady_clock::now() + kSpin;
    while (pending_.load(std::memory_order_acquire) != 0 && std::chrono::steady_clock::now() < spin_end)
      std::this_thread::yield();
    if (pending_.load(std::memory_order_acquire) != 0) {
      std::unique_lock<std::mutex> lock(mutex_);
      done_.wait(lock, [this] { return pending_.load(std::memory_order_acquire) == 0; });
    }
  }

  void worker_loop(int id) {
    std::uint64_t seen = 0;
    for (;;) {
      const auto spin_end = std::chrono::steady_clock::now() + kSpin;
      while (generation_.load(std::memory_order_acquire) == seen && std::chrono::steady_clock::now() < spin_end &&
             !stop_.load(std::memory_order_relaxed))
        std::this_thread::yield();
      {
        std::unique_lock<std::mutex> lock(mutex_);
        wake_.wait(lock, [&] {
          return stop_.load(std::memory_order_relaxed) || generation_.load(std::memory_order_acquire) != seen;
        });
        if (stop_.load(std::memory_order_relaxed)) return;
        seen = generation_.load(std::memory_order_acquire);
        if (id >= job_threads_) continue;
      }
      take_items(id);
      if (pending_.fetch_sub(1, std::memory_order_acq_rel) == 1) {
        std::lock_guard<std::mutex> lock(mutex_);  // pairs with the caller's predicate check
        done_.notify_one();
      }
    }
  }

  std::vector<std::thread> workers_;
  std::mutex call_mutex_;  // held by the one running job
  std::mutex mutex_;       // held while stop_ or the job's fields below change
  std::condition_variable wake_, done_;
  std::atomic<bool> stop_{false};
  std::atomic<std::uint64_t> generation_{0};
  Trampoline fn_ = nullptr;
  const void* body_ = nullptr;
  std::ptrdiff_t n_ = 0;
  int job_threads_ = 0;
  std::atomic<std::ptrdiff_t> next_{0};
  std::atomic<int> pending_{0};
};

/// How a batch entry point (pipeline/parallel.hpp, heatmap/decode_parallel.hpp) runs on threads.
struct ParallelOptions {
  /// Threads to use; <= 0: std::thread::hardware_concurrency(), or all of the pool's.
  /// Never more than N, nor than the pool's size.
  int threads = 0;
  /// The caller's pool to run on (not owned); null: start threads for the call.
  ThreadPool* pool = nullptr;
};

}  // namespace heatpose
