#pragma once
// ThreadSanitizer builds only (FORESTINV_SANITIZE=thread; see
// tests/sanitizers/tsan.supp): the part of TBB's API that forestinv uses,
// run on std::thread so that every hand-off between threads — start and
// join, an atomic chunk counter — is compiled with TSan and visible to it.
// Debian's libtbb is not instrumented: its work-stealing scheduler's
// synchronisation is invisible to TSan, which then reports every write
// after a parallel_for's join as a race (1266 reports on the odometry tests
// alone). Same semantics for what forestinv relies on: bodies run on several
// threads over disjoint subranges, an exception in a body reaches the caller,
// global_control caps the threads. Not for production: a thread per worker
// per call.
#include <algorithm>
#include <atomic>
#include <cstddef>
#include <exception>
#include <mutex>
#include <thread>
#include <vector>

namespace tbb {
namespace shim {

struct Controls {
  std::mutex mutex;
  std::vector<size_t> max_parallelism;  // the active global_controls' values
};
inline Controls& GlobalControls() {
  static Controls controls;
  return controls;
}

// The most restrictive active max_allowed_parallelism, else the hardware's
// (at least 2, so that a TSan run on one core still interleaves threads).
inline size_t Parallelism() {
  Controls& c = GlobalControls();
  std::lock_guard<std::mutex> lock(c.mutex);
  size_t n = std::max<size_t>(2, std::thread::hardware_concurrency());
  for (const size_t v : c.max_parallelism) n = std::min(n, v);
  return std::max<size_t>(1, n);
}

// Calls f(chunk) for every chunk in [0, chunks) on up to Parallelism()
// threads, the caller's included; rethrows the first exception a call threw
// once every thread has stopped.
template <class F>
void RunChunks(size_t chunks, const F& f) {
  const size_t threads = std::min(Parallelism(), chunks);
  if (threads <= 1) {
    for (size_t i = 0; i < chunks; ++i) f(i);
    return;
  }
  std::atomic<size_t> next{0};
  std::atomic<bool> failed{false};
  std::exception_ptr error;
  std::mutex error_mutex;
  auto worker = [&] {
    for (;;) {
      const size_t i = next.fetch_add(1);
      if (i >= chunks || failed.load()) return;
      try {
        f(i);
      } catch (...) {
        std::lock_guard<std::mutex> lock(error_mutex);
        if (!error) error = std::current_exception();
        failed.store(true);
      }
    }
  };
  std::vector<std::thread> pool;
  pool.reserve(threads - 1);
  for (size_t t = 1; t < threads; ++t) pool.emplace_back(worker);
  worker();
  for (auto& t : pool) t.join();
  if (error) std::rethrow_exception(error);
}

// How many pieces to cut n items into: pieces of at least `grain`, and
// enough of them (8 per thread) that the threads interleave.
inline size_t NumChunks(size_t n, size_t grain) {
  if (n == 0) return 0;
  const size_t by_grain = (n + std::max<size_t>(1, grain) - 1) / std::max<size_t>(1, grain);
  return std::max<size_t>(1, std::min(by_grain, 8 * Parallelism()));
}

}  // namespace shim
}  // namespace tbb
