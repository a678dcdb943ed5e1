#include "forestinv/segment/map_labels.hpp"

#include <gtest/gtest.h>

#include <random>

#include "forestinv/core/error.hpp"
#include "forestinv/core/semantic_class.hpp"

namespace forestinv::segment {
namespace {

// A flat 6 × 6 m patch of ground: enough for the geometric segmenter to run.
PointCloud GroundPatch() {
  PointCloud c;
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(0, 6);
  for (int i = 0; i < 4000; ++i) c.xyz.emplace_back(u(rng), u(rng), 0.0);
  return c;
}

TEST(MapLabelsTest, FindsTheSource) {
  PointCloud c = GroundPatch();
  EXPECT_EQ(FindLabelSource(c), LabelSource::kNone);
  auto& cls = c.AddField("classification", FieldType::kUInt8, 1);
  EXPECT_EQ(FindLabelSource(c), LabelSource::kNone);  // only "unclassified"
  cls[10] = 2;
  EXPECT_EQ(FindLabelSource(c), LabelSource::kNone);  // ground but no stems: find them geometrically
  cls[11] = 64;
  EXPECT_EQ(FindLabelSource(c), LabelSource::kClassification);
  c.AddField("label", FieldType::kUInt8, 1);
  EXPECT_EQ(FindLabelSource(c), LabelSource::kLabelField);  // the label field wins
}

TEST(MapLabelsTest, LasCodesMapToClasses) {
  PointCloud c;
  const int codes[] = {0, 1, 2, 3, 4, 5, 64, 6, 7, 9};
  const SemanticClass want[] = {SemanticClass::kUnlabelled, SemanticClass::kUnlabelled, SemanticClass::kGround,
                                SemanticClass::kFoliage,    SemanticClass::kFoliage,    SemanticClass::kFoliage,
                                SemanticClass::kTrunk,      SemanticClass::kOther,      SemanticClass::kOther,
                                SemanticClass::kOther};
  auto& cls = c.AddField("classification", FieldType::kUInt8);
  for (int code : codes) {
    c.xyz.emplace_back(0, 0, 0);
    cls.push_back(code);
  }
  const auto labels = LabelsFromCloud(c, LabelSource::kClassification);
  for (size_t i = 0; i < std::size(codes); ++i) {
    EXPECT_EQ(labels[i], static_cast<uint8_t>(want[i])) << "code " << codes[i];
  }
}

TEST(MapLabelsTest, MethodsPickTheirSource) {
  PointCloud c = GroundPatch();
  config::SegmentOptions o;
  // auto without labels: geometric (a flat patch is all ground).
  MapLabels a = LabelMap(c, o);
  EXPECT_EQ(a.method, "geometric");
  EXPECT_EQ(a.stats.class_points[static_cast<int>(SemanticClass::kGround)], c.size());
  // labels without labels: an error that says so.
  o.method = "labels";
  EXPECT_THROW(LabelMap(c, o), Error);
  // auto with a label field: those labels, untouched.
  auto& label = c.AddField("label", FieldType::kUInt8, 3);
  label[0] = 2;
  o.method = "auto";
  MapLabels b = LabelMap(c, o);
  EXPECT_EQ(b.method, "labels");
  EXPECT_EQ(b.source, LabelSource::kLabelField);
  EXPECT_EQ(b.labels[0], 2);
  EXPECT_EQ(b.labels[1], 3);
  // geometric ignores them.
  o.method = "geometric";
  EXPECT_EQ(LabelMap(c, o).labels[1], static_cast<uint8_t>(SemanticClass::kGround));
}

TEST(MapLabelsTest, BadLabelsAndOptionsAreErrors) {
  PointCloud c = GroundPatch();
  c.AddField("label", FieldType::kUInt8, 1)[7] = 9;
  EXPECT_THROW(LabelsFromCloud(c, LabelSource::kLabelField), Error);
  EXPECT_THROW(LabelsFromCloud(GroundPatch(), LabelSource::kNone), Error);
  config::SegmentOptions o;
  o.voxel_size_m = -1;
  EXPECT_THROW(LabelMap(GroundPatch(), o), Error);
}

}  // namespace
}  // namespace forestinv::segment
