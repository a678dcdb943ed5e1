#pragma once
// TSan stand-in for TBB (see shim_pool.h). The functional form: each piece
// reduced from `identity`, the pieces joined in range order.
#include <vector>

#include "tbb/blocked_range.h"
#include "tbb/shim_pool.h"

namespace tbb {

template <class Value, class T, class RealBody, class Reduction>
T parallel_reduce(const blocked_range<Value>& range, const T& identity, const RealBody& real_body,
                  const Reduction& reduction) {
  if (range.empty()) return identity;
  const size_t n = range.size();
  const size_t chunks = shim::NumChunks(n, range.grainsize());
  std::vector<T> partial(chunks, identity);
  shim::RunChunks(chunks, [&](size_t c) {
    const size_t lo = n * c / chunks, hi = n * (c + 1) / chunks;
    if (lo < hi) {
      partial[c] = real_body(blocked_range<Value>(static_cast<Value>(range.begin() + lo),
                                                  static_cast<Value>(range.begin() + hi), range.grainsize()),
                             identity);
    }
  });
  T out = identity;
  for (const T& p : partial) out = reduction(out, p);
  return out;
}

}  // namespace tbb
