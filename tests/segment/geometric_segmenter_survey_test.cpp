// The geometric segmenter on simulated surveys' truth maps, scored against the
// simulator's labels (SemanticKITTI IoU), and its heights above the
// provisional ground against the true DEM.
#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <iterator>
#include <string>
#include <vector>

#include "forestinv/config/sectioned_config.hpp"
#include "forestinv/core/semantic_class.hpp"
#include "forestinv/eval/segmentation_metrics.hpp"
#include "forestinv/io/cloud_file.hpp"
#include "forestinv/io/geotiff.hpp"
#include "forestinv/pipeline/simulate.hpp"
#include "forestinv/segment/geometric_segmenter.hpp"
#include "support/test_support.hpp"

namespace forestinv::segment {
namespace {

using ::forestinv::testing::ScratchDir;

// Lower bounds per survey: IoU of ground and trunk, mean IoU over ground, trunk
// and foliage (the classes these small plots hold in numbers: "other", logs
// and rocks, has 2–72 points in them), and the RMS of the height above the
// provisional ground against the true DEM on true ground points (m, an upper bound).
struct Bounds {
  double ground_iou, trunk_iou, miou3, ground_rms_m;
};
struct Survey {
  const char* name;
  const char* preset;
  std::vector<std::string> overrides;
  Bounds bounds;
};
const Survey kSurveys[] = {
    {"DemoSmall", "demo-small",
     {"scene.margin_m=4", "platform.duration_s=12", "platform.still_start_s=1", "sensor.points_per_second=60000",
      "run.threads=2"},
     {0.95, 0.93, 0.92, 0.03}},
    {"Slope20Deg", "slope-20deg",
     {"scene.plot_size_x_m=16", "scene.plot_size_y_m=16", "scene.margin_m=4", "platform.duration_s=12",
      "platform.still_start_s=1", "sensor.points_per_second=60000", "run.threads=2"},
     {0.95, 0.90, 0.91, 0.035}},
    {"DenseConiferUnderstory", "dense-conifer-understory",
     {"scene.plot_size_x_m=16", "scene.plot_size_y_m=16", "scene.margin_m=4", "platform.duration_s=12",
      "platform.still_start_s=1", "sensor.points_per_second=60000", "run.threads=2"},
     {0.90, 0.93, 0.90, 0.03}},
};

struct SurveyData {
  PointCloud map;
  std::vector<uint8_t> truth;
  std::vector<double> true_height_m;  // z − true DEM
};

const SurveyData& Data(int which) {
  static SurveyData data[std::size(kSurveys)];
  static bool done[std::size(kSurveys)] = {};
  if (!done[which]) {
    const Survey& survey = kSurveys[which];
    const ScratchDir dir;
    const auto start = std::chrono::steady_clock::now();
    const std::string sim = (dir.path() / "sim").string();
    pipeline::Simulate(
        config::ResolveSections<config::SimConfig>(pipeline::FindSimPreset(survey.preset), survey.overrides), sim,
        false);
    SurveyData& d = data[which];
    d.map = io::ReadPointCloud(sim + "/truth_map.pcd");
    const Raster dem = io::ReadGeoTiff(sim + "/dem.tif");
    const auto& label = d.map.Field("label");
    d.truth.resize(d.map.size());
    d.true_height_m.resize(d.map.size());
    for (size_t i = 0; i < d.map.size(); ++i) {
      d.truth[i] = static_cast<uint8_t>(label[i]);
      d.true_height_m[i] = d.map.xyz[i].z() - dem.Sample(d.map.xyz[i].x(), d.map.xyz[i].y());
    }
    d.map.RemoveField("label");  // the segmenter must not see the answer
    d.map.RemoveField("tree_id");
    std::printf("%s: simulated %zu points in %.1f s\n", survey.name, d.map.size(),
                std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
    done[which] = true;
  }
  return data[which];
}

class GeometricSegmenterSurveyTest : public ::testing::TestWithParam<int> {};

TEST_P(GeometricSegmenterSurveyTest, IoUAgainstTruth) {
  const SurveyData& data = Data(GetParam());
  SegmentStats stats;
  std::vector<float> h;
  const auto labels = SegmentGeometric(data.map, config::SegmentOptions(), &stats, &h);
  const eval::SegmentationMetrics m = eval::EvaluateSegmentation(data.truth, labels);
  std::printf("%s: %.3f s (%.2f M points/s), voxels %zu, trunk seeds %zu, pieces %zu kept %zu, grown %zu\n%s",
              kSurveys[GetParam()].name, stats.elapsed_s, stats.points / stats.elapsed_s / 1e6, stats.voxels,
              stats.trunk_seed_voxels, stats.trunk_pieces, stats.trunk_pieces_kept, stats.trunk_grown_voxels,
              m.Format().c_str());
  std::printf("steps: ground %.3f s, voxels %.3f s, features %.3f s, trunk %.3f s, labels %.3f s\n", stats.ground_s,
              stats.voxels_s, stats.features_s, stats.trunk_s, stats.labels_s);
  for (int t = 1; t < kNumSemanticClasses; ++t) {
    std::printf("truth %-8s:", SemanticClassName(static_cast<SemanticClass>(t)));
    for (int p = 0; p < kNumSemanticClasses; ++p) std::printf(" %9lld", static_cast<long long>(m.confusion[t][p]));
    std::printf("\n");
  }
  // Height above the provisional ground vs the true DEM, on true ground points.
  double sum = 0, sum_sq = 0;
  int64_t n = 0;
  for (size_t i = 0; i < h.size(); ++i) {
    if (data.truth[i] != static_cast<uint8_t>(SemanticClass::kGround) || !std::isfinite(h[i]) ||
        !std::isfinite(data.true_height_m[i])) {
      continue;  // the DEM raster ends a little short of the terrain mesh
    }
    const double e = h[i] - data.true_height_m[i];
    sum += e;
    sum_sq += e * e;
    ++n;
  }
  const double rms = std::sqrt(sum_sq / n);
  std::printf("ground height error on true ground: bias %+.3f m, RMS %.3f m over %lld points\n", sum / n, rms,
              static_cast<long long>(n));
  const double miou3 = (m.iou[1] + m.iou[2] + m.iou[3]) / 3;
  std::printf("mIoU over ground, trunk, foliage: %.3f\n", miou3);
  const Bounds& b = kSurveys[GetParam()].bounds;
  EXPECT_GE(m.iou[static_cast<int>(SemanticClass::kGround)], b.ground_iou);
  EXPECT_GE(m.iou[static_cast<int>(SemanticClass::kTrunk)], b.trunk_iou);
  EXPECT_GE(m.precision[static_cast<int>(SemanticClass::kTrunk)], 0.97);  // what clustering needs most
  EXPECT_GE(miou3, b.miou3);
  EXPECT_LE(rms, b.ground_rms_m);
  EXPECT_GT(n, 10000);

  // Stem tracking (segment.stem_tracking) finds bark in the crowns the
  // segmenter's band and bark test miss, without making other points trunk.
  config::SegmentOptions untracked;
  untracked.stem_tracking = false;
  const eval::SegmentationMetrics u = eval::EvaluateSegmentation(data.truth, SegmentGeometric(data.map, untracked));
  const int kTrunk = static_cast<int>(SemanticClass::kTrunk);
  std::printf("stem tracking: %zu stems, %zu points made trunk; trunk IoU %.3f without (precision %.3f, recall %.3f)\n",
              stats.tracked_stems, stats.tracked_points, u.iou[kTrunk], u.precision[kTrunk], u.recall[kTrunk]);
  EXPECT_GT(stats.tracked_points, 0u);
  EXPECT_GT(m.recall[kTrunk], u.recall[kTrunk] + 0.005);
  EXPECT_GT(m.iou[kTrunk], u.iou[kTrunk] + 0.005);
  EXPECT_GE(m.precision[kTrunk], u.precision[kTrunk] - 0.005);
}

// Logs and rocks (segment.debris, segment/debris.hpp) on a plot strewn with
// them: the presets above have too few for an IoU of "other" to mean much.
TEST(GeometricSegmenterSurveyTest, FindsLogsAndRocks) {
  const ScratchDir dir;
  const std::string sim = (dir.path() / "sim").string();
  pipeline::Simulate(config::ResolveSections<config::SimConfig>(
                         pipeline::FindSimPreset("demo-small"),
                         {"run.seed=41", "scene.logs_per_ha=150", "scene.rocks_per_ha=200", "platform.duration_s=12",
                          "platform.still_start_s=1", "sensor.points_per_second=60000", "run.threads=2"}),
                     sim, false);
  PointCloud map = io::ReadPointCloud(sim + "/truth_map.pcd");
  std::vector<uint8_t> truth(map.size());
  for (size_t i = 0; i < map.size(); ++i) truth[i] = static_cast<uint8_t>(map.Field("label")[i]);
  map.RemoveField("label");
  map.RemoveField("tree_id");
  SegmentStats stats;
  const eval::SegmentationMetrics m =
      eval::EvaluateSegmentation(truth, SegmentGeometric(map, config::SegmentOptions(), &stats));
  config::SegmentOptions without;
  without.debris = false;
  const eval::SegmentationMetrics u = eval::EvaluateSegmentation(truth, SegmentGeometric(map, without));
  constexpr int kGround = 1, kTrunk = 2, kOther = 4;
  std::printf("debris: %zu pieces, %zu points made other in %.3f s\nwith:\n%swithout:\n%s", stats.debris_pieces,
              stats.debris_points, stats.debris_s, m.Format().c_str(), u.Format().c_str());
  int64_t debris_points = 0;
  for (int p = 0; p < kNumSemanticClasses; ++p) debris_points += m.confusion[kOther][p];
  ASSERT_GT(debris_points, 3000);  // the plot has its debris (4394 points)
  // Measured 2026-12-24: other IoU 0.249 -> 0.434, mIoU 0.777 -> 0.828.
  EXPECT_GE(m.iou[kOther], 0.35);
  EXPECT_GT(m.iou[kOther], u.iou[kOther] + 0.1);
  EXPECT_GT(m.miou, u.miou + 0.02);
  EXPECT_GE(m.iou[kGround], u.iou[kGround] - 0.005);  // the ground beside them stays ground
  EXPECT_EQ(m.confusion[kTrunk][kOther], u.confusion[kTrunk][kOther]);  // trunk is not a candidate
}

TEST(GeometricSegmenterSurveyTest, IdenticalForOneAndTwoThreads) {
  const SurveyData& data = Data(2);  // the densest clutter
  std::vector<uint8_t> one, two;
  std::vector<float> h1, h2;
  {
    tbb::global_control c(tbb::global_control::max_allowed_parallelism, 1);
    one = SegmentGeometric(data.map, config::SegmentOptions(), nullptr, &h1);
  }
  {
    tbb::global_control c(tbb::global_control::max_allowed_parallelism, 2);
    two = SegmentGeometric(data.map, config::SegmentOptions(), nullptr, &h2);
  }
  EXPECT_EQ(one, two);
  EXPECT_EQ(h1, h2);
}

INSTANTIATE_TEST_SUITE_P(Surveys, GeometricSegmenterSurveyTest,
                         ::testing::Range(0, static_cast<int>(std::size(kSurveys))),
                         [](const ::testing::TestParamInfo<int>& param) { return kSurveys[param.param].name; });

}  // namespace
}  // namespace forestinv::segment
