#include "forestinv/segment/label_fusion.hpp"

#include <gtest/gtest.h>

#include "forestinv/core/error.hpp"

namespace forestinv::segment {
namespace {

constexpr uint8_t kGround = static_cast<uint8_t>(SemanticClass::kGround);
constexpr uint8_t kTrunk = static_cast<uint8_t>(SemanticClass::kTrunk);
constexpr uint8_t kFoliage = static_cast<uint8_t>(SemanticClass::kFoliage);
constexpr uint8_t kOther = static_cast<uint8_t>(SemanticClass::kOther);

TEST(LabelFusionTest, MostWeightWinsAndNearVotesOutweighFarOnes) {
  LabelFusion fusion(LabelFusionOptions{});  // 8 cm voxels, half weight at 15 m
  // Voxel A: two trunk votes at 0.6 vs three foliage votes at 0.3.
  const Eigen::Vector3d a(1.01, 1.01, 1.01);
  fusion.AddScan({a, a, a, a, a}, {kTrunk, kTrunk, kFoliage, kFoliage, kFoliage}, {0.6f, 0.6f, 0.3f, 0.3f, 0.3f},
                 {5, 5, 5, 5, 5});
  // Voxel B: one ground vote from 3 m outweighs two foliage votes from 45 m
  // (weight 1/(1 + 9) = 0.1 each against 1/(1 + 0.04) = 0.96).
  const Eigen::Vector3d b(2.01, 1.01, 1.01);
  fusion.AddScan({b, b, b}, {kGround, kFoliage, kFoliage}, {1, 1, 1}, {3, 45, 45});
  EXPECT_EQ(fusion.voxels(), 2u);
  size_t unvoted = 99;
  const auto labels = fusion.Labels({a + Eigen::Vector3d(0.05, 0.05, 0.05), b}, &unvoted);
  EXPECT_EQ(labels[0], kTrunk);
  EXPECT_EQ(labels[1], kGround);
  EXPECT_EQ(unvoted, 0u);
}

TEST(LabelFusionTest, EmptyVoxelsAskTheirNeighboursThenFallBackToOther) {
  LabelFusion fusion(LabelFusionOptions{});
  fusion.AddScan({{0.04, 0.04, 0.04}}, {kTrunk}, {0.9f}, {4});
  size_t unvoted = 0;
  // The next voxel over takes its neighbour's vote; one 1 m away has none.
  const auto labels = fusion.Labels({{0.12, 0.04, 0.04}, {1.0, 0.0, 0.0}}, &unvoted);
  EXPECT_EQ(labels[0], kTrunk);
  EXPECT_EQ(labels[1], kOther);
  EXPECT_EQ(unvoted, 1u);
}

TEST(LabelFusionTest, UnlabelledPointsDoNotVoteAndBadInputIsAnError) {
  LabelFusion fusion(LabelFusionOptions{});
  fusion.AddScan({{0, 0, 0}}, {0}, {1}, {1});
  EXPECT_EQ(fusion.voxels(), 0u);
  EXPECT_THROW(fusion.AddScan({{0, 0, 0}}, {kTrunk, kTrunk}, {1}, {1}), Error);
  LabelFusionOptions bad;
  bad.voxel_m = 0;
  EXPECT_THROW(LabelFusion{bad}, Error);
}

}  // namespace
}  // namespace forestinv::segment
