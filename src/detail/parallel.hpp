#pragma once
// Sweeps on all cores (issue 11, target 4): one parallel-for over the independent points of a sweep.
//
// Determinism: parallel_for(n, threads, f) calls f(i) exactly once for every i in [0, n) and f writes
// point i to its own slot; nothing is reduced across threads. A point is computed by the same code from
// the same inputs whichever thread runs it, so the result is bit-identical to the serial loop for any
// thread count and any schedule. (The schedule is a shared counter handing out the next index, not a
// fixed split into blocks: the points of a spectrum sweep differ in cost by orders of magnitude, so a
// block split would leave one core idle; the result is the same.) Reductions over the points, where a
// caller needs one, run afterwards on the calling thread in index order.
//
// Errors: if f throws for some points, the exception of the lowest such index is rethrown after all
// threads have joined, which is the one the serial loop would have thrown. Indices above a failed one
// are not started.
//
// Balance: parallel_for_costliest_first(costs, ...) hands the points out in decreasing estimated
// cost (LPT, longest processing time first), so that the last point started is a short one and the
// threads end together; with points handed out in index order, a sweep whose slowest points come
// last (an acceleration curve's lowest accelerations, a spectrum sweep's lowest velocities) ends with
// one thread running them alone. The order changes when a point runs, not what it computes: the
// result is the same as in index order. The lowest failing index is still the one rethrown: a point
// is skipped only if a lower index has failed, so every index below the lowest failure runs.
//
// Why std::jthread and not TBB (libtbb-dev is packaged): the sweeps have tens to thousands of points of
// 0.1 ms to seconds each, on a 2-core machine; a pool started per sweep costs ~50 us, nothing next to
// the work, and needs no dependency, no global scheduler and no task arena configuration for the
// thread-count option.
#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstddef>
#include <exception>
#include <functional>
#include <limits>
#include <mutex>
#include <numeric>
#include <span>
#include <system_error>
#include <thread>
#include <vector>

namespace scanbound::detail {

/// Threads to use: `threads` = 0 means the hardware concurrency (at least 1), and never more than the
/// number of tasks.
inline unsigned thread_count(unsigned threads, std::size_t tasks) {
  unsigned t = threads == 0 ? std::max(1u, std::thread::hardware_concurrency()) : threads;
  if (tasks < t) t = static_cast<unsigned>(std::max<std::size_t>(tasks, 1));
  return t;
}

/// Calls f(order[k]) for every k on up to `threads` threads (0 = hardware concurrency), the indices
/// started in the order given; `order` is a permutation of [0, order.size()). With 1 thread (or one
/// index) it runs f(0), f(1), ... in index order on this thread, whatever `order` says. `progress`,
/// if set, is called with the fraction of points done after each point, serialized (one call at a
/// time, from whichever thread finished the point).
template <class F>
void parallel_for_in_order(std::span<const std::size_t> order, unsigned threads, F&& f,
                           const std::function<void(double)>& progress = {}) {
  const std::size_t n = order.size();
  if (n == 0) return;
  const unsigned t = thread_count(threads, n);
  std::mutex progress_mutex;
  std::size_t done = 0;  // points finished, under progress_mutex
  auto report = [&] {  // under the lock: the fractions reported rise
    if (!progress) return;
    std::lock_guard lock(progress_mutex);
    progress(static_cast<double>(++done) / static_cast<double>(n));
  };
  if (t <= 1) {
    for (std::size_t i = 0; i < n; ++i) {
      f(i);
      report();
    }
    return;
  }
  constexpr std::size_t none = std::numeric_limits<std::size_t>::max();
  std::atomic<std::size_t> next{0};
  std::atomic<std::size_t> first_failed{none};
  std::mutex error_mutex;
  std::exception_ptr error;
  auto work = [&] {
    for (;;) {
      const std::size_t k = next.fetch_add(1, std::memory_order_relaxed);
      if (k >= n) return;
      const std::size_t i = order[k];
      if (i > first_failed.load(std::memory_order_relaxed)) continue;
      try {
        f(i);
      } catch (...) {
        std::lock_guard lock(error_mutex);
        if (i < first_failed.load()) {
          first_failed.store(i);
          error = std::current_exception();
        }
        continue;
      }
      report();
    }
  };
  {
    std::vector<std::jthread> pool;
    pool.reserve(t - 1);
    try {
      for (unsigned k = 1; k < t; ++k) pool.emplace_back(work);
    } catch (const std::system_error&) {  // no more threads: the ones started and this one share the work
    }
    work();
  }  // joins
  if (error) std::rethrow_exception(error);
}

/// Calls f(i) for every i in [0, n) on up to `threads` threads (0 = hardware concurrency, 1 = this
/// thread only, in index order), the indices started in increasing order.
template <class F>
void parallel_for(std::size_t n, unsigned threads, F&& f, const std::function<void(double)>& progress = {}) {
  std::vector<std::size_t> order(n);
  std::iota(order.begin(), order.end(), std::size_t{0});
  parallel_for_in_order(order, threads, std::forward<F>(f), progress);
}

/// The indices by decreasing cost, ties in index order (the start order of
/// parallel_for_costliest_first). A NaN cost counts as the largest.
inline std::vector<std::size_t> costliest_first(std::span<const double> costs) {
  std::vector<std::size_t> order(costs.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  auto key = [&](std::size_t i) { return std::isnan(costs[i]) ? std::numeric_limits<double>::infinity() : costs[i]; };
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return key(a) > key(b); });
  return order;
}

/// parallel_for over [0, costs.size()) with the points started costliest first (costs[i]: an
/// estimate of point i's work in any unit, e.g. its simulated steps). The same calls and results as
/// parallel_for; only the order in which the threads pick the points up differs.
template <class F>
void parallel_for_costliest_first(std::span<const double> costs, unsigned threads, F&& f,
                                  const std::function<void(double)>& progress = {}) {
  parallel_for_in_order(costliest_first(costs), threads, std::forward<F>(f), progress);
}

}  // namespace scanbound::detail
