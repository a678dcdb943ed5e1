#include "forestinv/io/cloud_file.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "forestinv/core/error.hpp"
#include "support/test_support.hpp"

namespace forestinv::io {
namespace {

using forestinv::testing::ScratchDir;
using forestinv::testing::WriteFile;

std::string ErrorOf(const std::string& path) {
  try {
    ReadPointCloud(path);
  } catch (const Error& e) {
    return e.what();
  }
  return "(no error)";
}

PointCloud SmallCloud() {
  PointCloud c;
  for (int i = 0; i < 50; ++i) c.xyz.emplace_back(0.25 * i, 1.0 - 0.125 * i, 2.0 + 0.5 * i);
  auto& label = c.AddField("label", FieldType::kUInt8);
  auto& tree = c.AddField("tree_id", FieldType::kInt32);
  for (int i = 0; i < 50; ++i) {
    label[size_t(i)] = i % 3;
    tree[size_t(i)] = i / 10 - 1;
  }
  return c;
}

TEST(CloudFile, RecognisesExtensionsInAnyCase) {
  EXPECT_TRUE(IsPointCloudFile("/a/map.las"));
  EXPECT_TRUE(IsPointCloudFile("map.LAS"));
  EXPECT_TRUE(IsPointCloudFile("scan.Pcd"));
  EXPECT_TRUE(IsPointCloudFile("x.ply"));
  EXPECT_FALSE(IsPointCloudFile("x.laz"));
  EXPECT_FALSE(IsPointCloudFile("x.bin"));
  EXPECT_FALSE(IsPointCloudFile("las"));
}

TEST(CloudFile, EveryFormatRoundTripsThroughTheDispatcher) {
  ScratchDir dir;
  const PointCloud in = SmallCloud();
  for (const char* name : {"m.las", "m.PCD", "m.ply"}) {
    WritePointCloud(dir / name, in);
    const PointCloud out = ReadPointCloud(dir / name);
    ASSERT_EQ(out.size(), in.size()) << name;
    // Multiples of 1/8 m: exact in float; LAS stores whole millimetres, so
    // only the integer-times-scale product may differ, in the last bits.
    for (size_t i = 0; i < in.size(); ++i) {
      ASSERT_LE((out.xyz[i] - in.xyz[i]).cwiseAbs().maxCoeff(), 1e-9) << name << " point " << i;
    }
    EXPECT_EQ(out.Field("label"), in.Field("label")) << name;
    EXPECT_EQ(out.Field("tree_id"), in.Field("tree_id")) << name;
    EXPECT_EQ(out.FindField("tree_id")->type, FieldType::kInt32) << name;
  }
}

TEST(CloudFile, MislabelledFilesSayWhatTheyAre) {
  ScratchDir dir;
  WritePointCloud(dir / "real.ply", SmallCloud());
  std::filesystem::rename(dir / "real.ply", dir / "fake.las");
  EXPECT_EQ(ErrorOf(dir / "fake.las"), dir / "fake.las" + ": named like a LAS file but its content is a PLY file");
  WritePointCloud(dir / "real.las", SmallCloud());
  std::filesystem::rename(dir / "real.las", dir / "fake.pcd");
  EXPECT_EQ(ErrorOf(dir / "fake.pcd"), dir / "fake.pcd" + ": named like a PCD file but its content is a LAS file");
  WritePointCloud(dir / "real.pcd", SmallCloud());
  std::filesystem::rename(dir / "real.pcd", dir / "fake.ply");
  EXPECT_EQ(ErrorOf(dir / "fake.ply"), dir / "fake.ply" + ": named like a PLY file but its content is a PCD file");
  WriteFile(dir / "text.las", "hello world, this is not a point cloud at all");
  EXPECT_EQ(ErrorOf(dir / "text.las"),
            dir / "text.las" + ": named like a LAS file but its content is not a known point-cloud format");
}

TEST(CloudFile, ReportsMissingAndUnknownFiles) {
  ScratchDir dir;
  EXPECT_EQ(ErrorOf(dir / "absent.las"), dir / "absent.las" + ": no such file");
  EXPECT_EQ(ErrorOf(dir.path().string()), dir.path().string() + ": no such file");  // a folder is not a file
  WriteFile(dir / "cloud.xyz", "1 2 3\n");
  EXPECT_EQ(ErrorOf(dir / "cloud.xyz"),
            dir / "cloud.xyz" + ": unknown point-cloud extension '.xyz' (expected .las, .pcd or .ply)");
  WriteFile(dir / "c.laz", "LASF");
  EXPECT_NE(ErrorOf(dir / "c.laz").find("LAZ is not supported"), std::string::npos);
  EXPECT_THROW(WritePointCloud(dir / "out.txt", SmallCloud()), Error);
}

TEST(CloudFile, ReadsTheSharedLasThroughTheDispatcher) {
  std::string path;
  FORESTINV_REQUIRE_SHARED("las/pdal_simple.las", path);
  EXPECT_EQ(ReadPointCloud(path).size(), 1065u);
}

TEST(CloudFile, StoreValueRoundsAndClampsIntegers) {
  char b[8];
  auto through = [&](FieldType t, double v) {
    StoreValue(t, v, b);
    return LoadValue(t, b);
  };
  EXPECT_EQ(through(FieldType::kUInt8, 300), 255);
  EXPECT_EQ(through(FieldType::kUInt8, -4), 0);
  EXPECT_EQ(through(FieldType::kUInt8, 2.6), 3);
  EXPECT_EQ(through(FieldType::kInt8, -200), -128);
  EXPECT_EQ(through(FieldType::kInt16, -2.5), -2);  // round half to even
  EXPECT_EQ(through(FieldType::kUInt32, 5e9), 4294967295.0);
  EXPECT_EQ(through(FieldType::kInt32, std::nan("")), 0);
  EXPECT_EQ(through(FieldType::kFloat32, 0.1), double(0.1f));
  EXPECT_EQ(through(FieldType::kFloat64, 0.1), 0.1);
  EXPECT_TRUE(std::isnan(through(FieldType::kFloat32, std::nan(""))));
}

TEST(CloudFile, Float64CoordinatesOnlyWhenFloatWouldLoseMillimetres) {
  PointCloud c;
  c.xyz = {Eigen::Vector3d(9999, -9999, 0)};
  EXPECT_FALSE(NeedsFloat64Coordinates(c));
  c.xyz.emplace_back(0, -10000.5, 0);
  EXPECT_TRUE(NeedsFloat64Coordinates(c));
}

}  // namespace
}  // namespace forestinv::io
