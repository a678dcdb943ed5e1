#include "forestinv/core/point_cloud.hpp"

#include <gtest/gtest.h>

#include "forestinv/core/error.hpp"

namespace forestinv {
namespace {

PointCloud ThreePoints() {
  PointCloud c;
  c.xyz = {{0, 0, 0}, {1, 2, 3}, {4, 5, 6}};
  auto& label = c.AddField("label", FieldType::kUInt8);
  label = {1, 2, 3};
  return c;
}

TEST(PointCloudTest, FieldsKeepTypeAndValues) {
  PointCloud c = ThreePoints();
  EXPECT_TRUE(c.HasField("label"));
  EXPECT_EQ(c.FindField("label")->type, FieldType::kUInt8);
  EXPECT_EQ(c.Field("label")[2], 3);
  EXPECT_THROW(c.Field("tree_id"), Error);
  auto& h = c.AddField("height_m", FieldType::kFloat32, 7.0);
  EXPECT_EQ(h.size(), 3u);
  EXPECT_EQ(h[1], 7.0);
  c.RemoveField("height_m");
  EXPECT_FALSE(c.HasField("height_m"));
}

TEST(PointCloudTest, FilterKeepsFieldsAligned) {
  PointCloud c = ThreePoints();
  c.Filter({true, false, true});
  ASSERT_EQ(c.size(), 2u);
  EXPECT_EQ(c.xyz[1], Eigen::Vector3d(4, 5, 6));
  EXPECT_EQ(c.Field("label")[1], 3);
  c.CheckConsistent();
}

TEST(PointCloudTest, PushBackFromFillsMissingFieldsWithZero) {
  const PointCloud src = ThreePoints();
  PointCloud dst;
  dst.AddField("label", FieldType::kUInt8);
  dst.AddField("tree_id", FieldType::kInt32);
  dst.PushBackFrom(src, 1);
  EXPECT_EQ(dst.Field("label")[0], 2);
  EXPECT_EQ(dst.Field("tree_id")[0], 0);
}

TEST(PointCloudTest, InconsistentFieldIsReported) {
  PointCloud c = ThreePoints();
  c.FindField("label")->values.pop_back();
  EXPECT_THROW(c.CheckConsistent(), Error);
}

TEST(PointCloudTest, FieldTypeSizes) {
  EXPECT_EQ(FieldTypeSize(FieldType::kUInt16), 2);
  EXPECT_EQ(FieldTypeSize(FieldType::kFloat64), 8);
  EXPECT_STREQ(FieldTypeName(FieldType::kInt32), "int32");
}

}  // namespace
}  // namespace forestinv

namespace forestinv {
namespace {

TEST(PointCloudTest, FieldReferencesSurviveAddingMoreFields) {
  PointCloud c;
  c.xyz = {{0, 0, 0}};
  auto& first = c.AddField("a", FieldType::kFloat32);
  for (int i = 0; i < 40; ++i) c.AddField("f" + std::to_string(i), FieldType::kUInt8);
  first[0] = 5.0;  // would write into freed memory if fields could move
  EXPECT_EQ(c.Field("a")[0], 5.0);
}

}  // namespace
}  // namespace forestinv
