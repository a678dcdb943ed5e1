// ChunkedVector keeps what it holds in place as it grows; HugePageArray starts
// zeroed, small or large (the large ones mapped afresh), and moves without copying.
#include <gtest/gtest.h>

#include <cstdint>
#include <utility>

#include "forestinv/core/chunked_vector.hpp"
#include "forestinv/core/huge_page_array.hpp"

namespace forestinv {
namespace {

TEST(ChunkedVector, GrowsAcrossChunksWithoutMovingElements) {
  ChunkedVector<uint64_t, 4> v;  // chunks of 16
  EXPECT_TRUE(v.empty());
  v.push_back(7);
  const uint64_t* first = &v[0];
  for (uint64_t i = 1; i < 100; ++i) v.push_back(7 + 3 * i);
  ASSERT_EQ(v.size(), 100u);
  EXPECT_EQ(&v[0], first);  // never moved
  for (uint64_t i = 0; i < 100; ++i) EXPECT_EQ(v[i], 7 + 3 * i);
  v[50] = 1;
  EXPECT_EQ(v[50], 1u);
  EXPECT_EQ(v[49], 7u + 3 * 49);
  EXPECT_EQ(v[51], 7u + 3 * 51);
}

TEST(HugePageArray, StartsZeroedSmallOrLargeAndMoves) {
  HugePageArray<uint32_t> small(100);
  // Above the huge-page size: the mapped path.
  HugePageArray<uint64_t> large(3 * HugePageArray<uint64_t>::kHugePage / sizeof(uint64_t) + 5);
  ASSERT_EQ(small.size(), 100u);
  for (size_t i = 0; i < small.size(); ++i) ASSERT_EQ(small[i], 0u);
  for (size_t i = 0; i < large.size(); i += 4099) ASSERT_EQ(large[i], 0u);
  ASSERT_EQ(large[large.size() - 1], 0u);
  large[large.size() - 1] = 42;
  small[99] = 9;
  HugePageArray<uint64_t> moved(std::move(large));
  EXPECT_EQ(large.size(), 0u);
  EXPECT_EQ(moved[moved.size() - 1], 42u);
  HugePageArray<uint32_t> other;
  other = std::move(small);
  EXPECT_EQ(other.size(), 100u);
  EXPECT_EQ(other[99], 9u);
  other.swap(small);
  EXPECT_EQ(small[99], 9u);
  EXPECT_EQ(other.size(), 0u);
}

}  // namespace
}  // namespace forestinv
