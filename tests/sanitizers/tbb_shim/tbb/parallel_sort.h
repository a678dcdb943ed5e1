#pragma once
// TSan stand-in for TBB (see shim_pool.h): a plain sort (nothing is shared).
#include <algorithm>
#include <functional>

namespace tbb {

template <class RandomIt, class Compare>
void parallel_sort(RandomIt begin, RandomIt end, const Compare& compare) {
  std::sort(begin, end, compare);
}

template <class RandomIt>
void parallel_sort(RandomIt begin, RandomIt end) {
  std::sort(begin, end);
}

}  // namespace tbb
