#pragma once
// Fixtures shared by the PointCloud2 tests (pointcloud2_decode and
// point_time_detect): a synthetic sweep decoded, and its offsets checked
// against the truth it was made from.
#include <gtest/gtest.h>

#include <cstdint>
#include <vector>

#include "forestinv/io/pointcloud2_decode.hpp"
#include "support/bag_writer.hpp"

namespace forestinv::io::pointcloud2_test {

inline constexpr int64_t kStamp = 1'700'000'000'123'456'789;
inline constexpr const char* kWhere = "survey.bag: /points message 3";

inline PointCloud2DecodeResult Decode(const testing::SyntheticCloud& cloud,
                                      const PointCloud2DecodeOptions& options = {}) {
  std::vector<uint8_t> storage;
  return DecodePointCloud2(cloud.Pack(&storage), options, kWhere);
}

// Every decoded offset equals the truth within `tolerance_ns`.
inline void ExpectOffsets(const PointCloud2DecodeResult& r, const testing::SyntheticCloud& truth,
                          double tolerance_ns) {
  ASSERT_TRUE(r.scan.has_point_time);
  const auto& offsets = r.scan.cloud.Field(fields::kTimeOffsetNs);
  ASSERT_EQ(offsets.size(), truth.size());
  for (size_t i = 0; i < offsets.size(); ++i) {
    ASSERT_NEAR(offsets[i], truth.sweep_time_s[i] * 1e9, tolerance_ns) << "point " << i;
  }
  EXPECT_GT(offsets.back(), 0.09e9);  // the sweep really spans ~0.1 s
}

}  // namespace forestinv::io::pointcloud2_test
