// heatpose: keypoint heatmaps -> 6D object poses. MIT licence.
/// \file core/detail/parallel.hpp
/// parallel_for over [0, n) on a caller's ThreadPool, or on std::threads started for the
/// call (no OpenMP): the threads (the calling one among them) take the next index from a
/// shared counter, which balances items of uneven cost. Each item is computed by the same code as
/// in a serial loop, so results do not depend on the thread count or the schedule. Only the
/// batch headers (pipeline/parallel.hpp, heatmap/decode_parallel.hpp) include this (it costs
/// <thread>).
#pragma once

#include <algorithm>
#include <atomic>
#include <cstddef>
#include <thread>
#include <vector>

#include "heatpose/core/thread_pool.hpp"

namespace heatpose {
namespace detail {

/// The threads a request resolves to: threads <= 0 means std::thread::hardware_concurrency()
/// (1 if unknown), never more than n.
inline int parallel_thread_count(int threads, std::ptrdiff_t n) {
  if (threads <= 0) threads = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  return static_cast<int>(std::max<std::ptrdiff_t>(1, std::min<std::ptrdiff_t>(threads, n)));
}

/// The threads parallel_for(n, threads, pool, ...) uses: as above, capped by the pool's size.
inline int parallel_thread_count(int threads, const ThreadPool* pool, std::ptrdiff_t n) {
  if (pool == nullptr) return parallel_thread_count(threads, n);
  return parallel_thread_count(threads <= 0 ? pool->size() : std::min(threads, pool->size()), n);
}

/// Calls body(thread, i) once for every i in [0, n), on parallel_thread_count(threads, n)
/// threads; `thread` in [0, that count) identifies the calling thread (for per-thread
/// scratch memory), 0 being the caller's. body must not throw.
template <typename Body>
void parallel_for(std::ptrdiff_t n, int threads, const Body& body) {
  const int t = parallel_thread_count(threads, n);
  if (t <= 1) {
    for (std::ptrdiff_t i = 0; i < n; ++i) body(0, i);
    return;
  }
  std::atomic<std::ptrdiff_t> next{0};
  auto work = [&](int thread) {
    for (std::ptrdiff_t i = next.fetch_add(1, std::memory_order_relaxed); i < n;
         i = next.fetch_add(1, std::memory_order_relaxed))
      body(thread, i);
  };
  std::vector<std::thread> workers;
  workers.reserve(static_cast<std::size_t>(t - 1));
  for (int c = 1; c < t; ++c) workers.emplace_back(work, c);
  work(0);
  for (std::thread& w : workers) w.join();
}

/// As above, on `pool`'s threads when it is not null (no thread started per call).
template <typename Body>
void parallel_for(std::ptrdiff_t n, int threads, ThreadPool* pool, const Body& body) {
  if (pool != nullptr)
    pool->parallel_for(n, threads, body);
  else
    parallel_for(n, threads, body);
}

}  // namespace detail
}  // namespace heatpose
