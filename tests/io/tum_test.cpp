#include "forestinv/io/tum.hpp"

#include <gtest/gtest.h>

#include "forestinv/core/error.hpp"
#include "support/test_support.hpp"

namespace forestinv::io {
namespace {

using ::forestinv::testing::ScratchDir;
using ::forestinv::testing::WriteFile;

TEST(TumTest, StampsKeepEveryNanosecond) {
  EXPECT_EQ(FormatStampSeconds(1700000000123456789LL), "1700000000.123456789");
  EXPECT_EQ(FormatStampSeconds(5), "0.000000005");
  int64_t ns = 0;
  ASSERT_TRUE(ParseStampSeconds("1700000000.123456789", &ns));
  EXPECT_EQ(ns, 1700000000123456789LL);
  ASSERT_TRUE(ParseStampSeconds("12.5", &ns));
  EXPECT_EQ(ns, 12500000000LL);
  EXPECT_FALSE(ParseStampSeconds("12.5x", &ns));
  EXPECT_FALSE(ParseStampSeconds("", &ns));
}

TEST(TumTest, RoundTrip) {
  ScratchDir dir;
  std::vector<StampedPose> poses(2);
  poses[0].stamp_ns = 1700000000000000001LL;
  poses[1].stamp_ns = 1700000000100000000LL;
  poses[1].world_from_body = Eigen::Translation3d(1, 2, 3) * Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ());
  WriteTum(dir / "t.tum", poses);
  const auto back = ReadTum(dir / "t.tum");
  ASSERT_EQ(back.size(), 2u);
  EXPECT_EQ(back[0].stamp_ns, poses[0].stamp_ns);
  EXPECT_TRUE(back[1].world_from_body.isApprox(poses[1].world_from_body, 1e-6));
}

TEST(TumTest, MalformedLineIsNamed) {
  ScratchDir dir;
  WriteFile(dir / "bad.tum", "# header\n1.0 0 0 0 0 0 0 1\n2.0 0 0\n");
  try {
    ReadTum(dir / "bad.tum");
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("bad.tum:3"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace forestinv::io
