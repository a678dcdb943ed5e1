#pragma once
// TSan stand-in for TBB (see shim_pool.h): every function on a thread of its own.
#include <functional>
#include <vector>

#include "tbb/shim_pool.h"

namespace tbb {

template <class... Functions>
void parallel_invoke(const Functions&... functions) {
  const std::vector<std::function<void()>> calls = {std::function<void()>(functions)...};
  shim::RunChunks(calls.size(), [&](size_t i) { calls[i](); });
}

}  // namespace tbb
