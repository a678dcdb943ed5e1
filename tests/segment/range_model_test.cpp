#include "forestinv/segment/range_model.hpp"

#include <gtest/gtest.h>

#include "forestinv/core/semantic_class.hpp"
#include "forestinv/segment/range_segmenter.hpp"
#include "support/test_support.hpp"

namespace forestinv::segment {
namespace {

using forestinv::testing::ErrorOf;
using forestinv::testing::ScratchDir;

RangeModelMeta SmallMeta() {
  RangeModelMeta meta;
  meta.sensor = "mid360";
  meta.spec.rows = 8;
  meta.spec.cols = 64;
  meta.shape.widths = {8, 8, 16, 16};
  meta.mean = {1, 2, 3, 4, 5, 0};
  meta.stddev = {2, 2, 2, 2, 2, 1};
  meta.training = {{"command", "forestinv train-seg x"}};
  return meta;
}

TEST(RangeModelTest, DescriptionRoundTripsThroughTheFile) {
  ScratchDir dir;
  WriteInitialModel(dir / "m.pt", SmallMeta(), 3);
  const RangeModelMeta back = ReadRangeModelMeta(dir / "m.pt");
  EXPECT_EQ(back.sensor, "mid360");
  EXPECT_TRUE(back.spec == SmallMeta().spec);
  EXPECT_TRUE(back.shape == SmallMeta().shape);
  EXPECT_EQ(back.mean, SmallMeta().mean);
  EXPECT_EQ(back.training["command"], "forestinv train-seg x");
}

TEST(RangeModelTest, AnotherClassSetOrInputIsAClearError) {
  nlohmann::json j = MetaToJson(SmallMeta());
  j["classes"] = {"ground", "vegetation"};
  EXPECT_NE(ErrorOf([&] { MetaFromJson(j, "m.pt"); }).find("model classes are [ground, vegetation]"),
            std::string::npos);
  j = MetaToJson(SmallMeta());
  j["network"]["in_channels"] = 4;
  EXPECT_NE(ErrorOf([&] { MetaFromJson(j, "m.pt"); }).find("4 inputs"), std::string::npos);
  j = MetaToJson(SmallMeta());
  j["version"] = 99;
  EXPECT_NE(ErrorOf([&] { MetaFromJson(j, "m.pt"); }).find("version 99"), std::string::npos);
  j = MetaToJson(SmallMeta());
  j["projection"]["cols"] = 60;
  EXPECT_NE(ErrorOf([&] { MetaFromJson(j, "m.pt"); }).find("cols"), std::string::npos);
}

TEST(RangeModelTest, FilesThatAreNotModelsNameThePathAndTheProblem) {
  ScratchDir dir;
  forestinv::testing::WriteFile(dir / "text.pt", "hello");
  EXPECT_EQ(ErrorOf([&] { ReadRangeModelMeta(dir / "text.pt"); }),
            dir / "text.pt" + ": not a forestinv range-image model (not a libtorch archive)");
  EXPECT_EQ(ErrorOf([&] { ReadRangeModelMeta(dir / "missing.pt"); }), dir / "missing.pt" + ": model file not found");
  EXPECT_NE(ErrorOf([&] { ReadRangeModelMeta(dir.path().string()); }).find("is a directory"), std::string::npos);
}

TEST(RangeSegmenterTest, LabelsEveryPointAndCallsTinyScansOther) {
  ScratchDir dir;
  WriteInitialModel(dir / "m.pt", SmallMeta(), 3);
  const RangeSegmenter segmenter(dir / "m.pt", RangeSegmenterOptions{});
  PointCloud scan;
  for (int i = 0; i < 500; ++i) {
    const double a = i * 0.0125;
    scan.xyz.emplace_back(6 * std::cos(a), 6 * std::sin(a), -1 + 0.004 * i);
  }
  const ScanLabels labels = segmenter.Label(scan);
  ASSERT_EQ(labels.label.size(), scan.size());
  EXPECT_FALSE(labels.too_few_points);
  for (size_t i = 0; i < scan.size(); ++i) {
    EXPECT_GE(labels.label[i], 1);
    EXPECT_LE(labels.label[i], 4);
    EXPECT_GE(labels.confidence[i], 0.0f);
    EXPECT_LE(labels.confidence[i], 1.0f);
  }
  PointCloud tiny;
  tiny.xyz.assign(10, Eigen::Vector3d(3, 0, 0));
  const ScanLabels few = segmenter.Label(tiny);
  EXPECT_TRUE(few.too_few_points);
  for (uint8_t l : few.label) EXPECT_EQ(l, static_cast<uint8_t>(SemanticClass::kOther));
}

}  // namespace
}  // namespace forestinv::segment
