#pragma once
// TSan stand-in for TBB (see shim_pool.h).
#include <type_traits>

#include "tbb/blocked_range.h"
#include "tbb/shim_pool.h"

namespace tbb {

template <class Value, class Body>
void parallel_for(const blocked_range<Value>& range, const Body& body) {
  if (range.empty()) return;
  const size_t n = range.size();
  const size_t chunks = shim::NumChunks(n, range.grainsize());
  shim::RunChunks(chunks, [&](size_t c) {
    const size_t lo = n * c / chunks, hi = n * (c + 1) / chunks;
    if (lo < hi) {
      body(blocked_range<Value>(static_cast<Value>(range.begin() + lo), static_cast<Value>(range.begin() + hi),
                                range.grainsize()));
    }
  });
}

template <class Index, class Function, class = std::enable_if_t<std::is_integral_v<Index>>>
void parallel_for(Index first, Index last, const Function& f) {
  if (!(first < last)) return;
  parallel_for(blocked_range<Index>(first, last), [&](const blocked_range<Index>& r) {
    for (Index i = r.begin(); i < r.end(); ++i) f(i);
  });
}

template <class Index, class Function, class = std::enable_if_t<std::is_integral_v<Index>>>
void parallel_for(Index first, Index last, Index step, const Function& f) {
  if (!(first < last) || step <= 0) return;
  const Index count = (last - first + step - 1) / step;
  parallel_for(Index{0}, count, [&](Index k) { f(first + k * step); });
}

}  // namespace tbb
