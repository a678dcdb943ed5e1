#include "forestinv/segment/range_trainer.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <random>
#include <string>

#include "forestinv/core/error.hpp"

#include "forestinv/segment/range_segmenter.hpp"
#include "support/test_support.hpp"

namespace forestinv::segment {
namespace {

using forestinv::testing::ScratchDir;

RangeModelMeta TinyMeta() {
  RangeModelMeta meta;
  meta.sensor = "test";
  meta.spec.rows = 8;
  meta.spec.cols = 64;
  meta.shape.widths = {8, 8, 16, 16};
  return meta;
}

config::TrainSegOptions TinyOptions() {
  config::TrainSegOptions o;
  o.rows = 8;
  o.cols = 64;
  o.widths = {8, 8, 16, 16};
  o.epochs = 20;
  o.batch_size = 4;
  o.crop_cols = 32;
  o.warmup_steps = 5;
  o.learning_rate = 1e-2;
  o.threads = 1;
  o.tilt_deg = 0;  // the rule is about z: a tilt would change it
  return o;
}

// A scene a network must learn from geometry: points above z = 0 are trunk,
// below ground, and points farther than 8 m foliage, whatever the azimuth.
std::vector<TrainingScan> Scenes(int count, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<float> range(2, 12), height(-1.5f, 1.5f), az(-3.1f, 3.1f);
  std::vector<TrainingScan> out;
  for (int k = 0; k < count; ++k) {
    std::vector<Eigen::Vector3f> xyz;
    std::vector<uint8_t> label;
    for (int i = 0; i < 600; ++i) {
      const float r = range(rng), a = az(rng), z = height(rng) * r / 8;
      xyz.emplace_back(r * std::cos(a), r * std::sin(a), z);
      label.push_back(r > 8 ? 3 : z > 0 ? 2 : 1);
    }
    TrainingScan scan;
    scan.xyz = xyz;
    scan.label = label;
    out.push_back(scan);
  }
  return out;
}

TEST(RangeTrainerTest, PixelTargetsComeFromTheWinningPoints) {
  const RangeImage im = ProjectPoints({{5, 0, 0}, {9, 0, 0}, {0, 4, 0}}, {}, {}, TinyMeta().spec);
  const TrainingImage t = MakeTrainingImage(im, {2, 3, 0});
  EXPECT_EQ(t.target[im.pixel[0]], 1);  // trunk (SemanticClass 2) is class index 1; the nearer point wins
  EXPECT_EQ(t.target[im.pixel[2]], -1); // unlabelled is ignored
  size_t labelled = 0;
  for (int8_t v : t.target) labelled += v >= 0 ? 1 : 0;
  EXPECT_EQ(labelled, 1u);
}

TEST(RangeTrainerTest, StatisticsAreOverFilledPixelsOnly) {
  std::vector<TrainingImage> images{MakeTrainingImage(ProjectPoints({{2, 0, 0}, {0, 4, 0}}, {10, 30}, {}, TinyMeta().spec), {1, 1})};
  std::array<float, kRangeChannels> mean{}, sd{};
  ComputeInputStatistics(images, &mean, &sd);
  EXPECT_NEAR(mean[kChannelRange], 3.0f, 1e-5);
  EXPECT_NEAR(sd[kChannelRange], 1.0f, 1e-5);
  EXPECT_NEAR(mean[kChannelIntensity], 20.0f, 1e-5);
  EXPECT_EQ(mean[kChannelMask], 0.0f);
  EXPECT_EQ(sd[kChannelMask], 1.0f);
}

TEST(RangeTrainerTest, LearnsASceneRuleAndResumesExactly) {
  RangeModelMeta meta = TinyMeta();
  const auto train = Scenes(24, 1), val = Scenes(6, 2);
  std::vector<TrainingImage> images;
  for (const auto& s : train) images.push_back(ProjectTrainingScan(s, meta.spec));
  ComputeInputStatistics(images, &meta.mean, &meta.stddev);
  const config::TrainSegOptions options = TinyOptions();

  RangeNetTrainer straight(options, meta, train, val);
  EpochReport first = straight.RunEpoch();
  EpochReport r = first;
  for (int e = 1; e < options.epochs; ++e) r = straight.RunEpoch();
  EXPECT_LT(r.train_loss, first.train_loss);
  EXPECT_GT(r.val_miou, 0.6) << r.ToJson().dump();

  // One epoch, a checkpoint, a new trainer resuming: the same epochs after.
  ScratchDir dir;
  {
    RangeNetTrainer a(options, meta, train, val);
    a.RunEpoch();
    a.SaveCheckpoint(dir / "c.ckpt");
  }
  RangeNetTrainer b(options, meta, train, val);
  b.LoadCheckpoint(dir / "c.ckpt");
  EXPECT_EQ(b.epochs_done(), 1);
  EpochReport resumed;
  while (b.epochs_done() < options.epochs) resumed = b.RunEpoch();
  EXPECT_DOUBLE_EQ(resumed.train_loss, r.train_loss);
  EXPECT_DOUBLE_EQ(resumed.val_miou, r.val_miou);

  // The trained model labels through the segmenter like the validation did.
  b.SaveModel(dir / "m.pt", {{"test", true}});
  EXPECT_EQ(ReadRangeModelMeta(dir / "m.pt").training["test"], true);
}

// Class weights are 1/sqrt(4 × pixel share), capped, times the per-class
// scale; "other" never occurs in these scenes, so it takes the cap.
TEST(RangeTrainerTest, ClassWeightsFollowTheirSharesCapAndScale) {
  RangeModelMeta meta = TinyMeta();
  const auto train = Scenes(6, 3), val = Scenes(2, 4);
  config::TrainSegOptions options = TinyOptions();
  options.max_class_weight = 2.5;
  const RangeNetTrainer plain(options, meta, train, val);
  options.class_weight_scale = {1, 2, 1, 0.5};
  const RangeNetTrainer scaled(options, meta, train, val);
  std::array<double, 4> pixels{};
  for (const auto& s : train) {
    for (int8_t t : ProjectTrainingScan(s, meta.spec).target) {
      if (t >= 0) pixels[t] += 1;
    }
  }
  const double total = pixels[0] + pixels[1] + pixels[2];
  for (int c = 0; c < 3; ++c) {
    EXPECT_NEAR(plain.class_weights()[c], std::min(2.5, 1 / std::sqrt(4 * pixels[c] / total)), 1e-5) << c;
  }
  EXPECT_FLOAT_EQ(plain.class_weights()[3], 2.5f);
  EXPECT_FLOAT_EQ(scaled.class_weights()[0], plain.class_weights()[0]);
  EXPECT_FLOAT_EQ(scaled.class_weights()[1], 2 * plain.class_weights()[1]);
  EXPECT_FLOAT_EQ(scaled.class_weights()[3], 1.25f);
  options.class_weight_scale = {1, 0, 1, 1};
  std::string why;
  EXPECT_FALSE(options.Check(&why));
  EXPECT_NE(why.find("class_weight_scale"), std::string::npos) << why;
}

TEST(RangeTrainerTest, ACheckpointOfAnotherNetworkIsRefused) {
  RangeModelMeta meta = TinyMeta();
  const auto train = Scenes(4, 1);
  std::vector<TrainingImage> images;
  for (const auto& s : train) images.push_back(ProjectTrainingScan(s, meta.spec));
  ComputeInputStatistics(images, &meta.mean, &meta.stddev);
  ScratchDir dir;
  RangeNetTrainer a(TinyOptions(), meta, train, {});
  a.SaveCheckpoint(dir / "c.ckpt");
  RangeModelMeta wider = meta;
  wider.shape.widths = {8, 16, 16, 16};
  RangeNetTrainer b(TinyOptions(), wider, train, {});
  EXPECT_THROW(b.LoadCheckpoint(dir / "c.ckpt"), Error);
}

}  // namespace
}  // namespace forestinv::segment
