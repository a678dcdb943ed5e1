// `forestinv train-seg` and `forestinv evaluate segmentation` as a user runs
// them: a tiny network trained for two epochs on a simulated survey, the
// model's record of how it was made, resuming, and the one-line errors.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>

#include "e2e_support.hpp"
#include "forestinv/core/point_cloud.hpp"
#include "forestinv/io/cloud_file.hpp"
#include "forestinv/segment/range_model.hpp"

namespace forestinv::e2e {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using testing::RunForestinv;

constexpr const char* kTiny =
    " --set train.rows=8 --set train.cols=64 --set train.crop_cols=32 --set 'train.widths=[8,8,8,8]'"
    " --set train.batch_size=4 --threads 1";

TEST(TrainSegTest, TrainsResumesAndEvaluatesATinyNetwork) {
  testing::ScratchDir dir;
  ASSERT_EQ(SimulateTinySurvey(dir / "sim", 3, 3.0), "");
  const std::string model = dir / "tiny.pt";

  auto r = RunForestinv("--quiet train-seg " + Quote(dir / "sim") + " --out " + Quote(model) + " --epochs 2" + kTiny);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  ASSERT_TRUE(fs::exists(model));
  EXPECT_FALSE(fs::exists(model + ".ckpt")) << "the checkpoint goes once training completes";
  const segment::RangeModelMeta meta = segment::ReadRangeModelMeta(model);
  EXPECT_EQ(meta.sensor, "mid360");
  EXPECT_EQ(meta.spec.cols, 64);
  EXPECT_THAT(meta.training["command"].get<std::string>(), HasSubstr("train-seg"));
  EXPECT_EQ(meta.training["epochs"].size(), 2u);
  EXPECT_GT(meta.training["train_images"].get<int>(), 5);
  EXPECT_GT(meta.training["validation_images"].get<int>(), 0);

  // Nothing to resume from: a clear error, and the model stays as it was.
  r = RunForestinv("--quiet train-seg " + Quote(dir / "sim") + " --out " + Quote(model) + " --resume" + kTiny);
  EXPECT_NE(r.exit_code, 0);
  EXPECT_THAT(r.output, HasSubstr("tiny.pt.ckpt: no checkpoint to resume from"));
  EXPECT_EQ(segment::ReadRangeModelMeta(model).training["epochs"].size(), 2u);

  // The segment stage with method network: every scan labelled, the votes
  // fused into the odometry map, the model recorded in the manifest.
  const std::string work = dir / "work";
  const std::string extrinsic = " --set 'input.imu_from_lidar_xyz_qxyzw=[0,0,0.1,0,0,0,1]'";
  r = RunForestinv("--quiet odometry " + Quote(dir / "sim/survey.bag") + " --work " + Quote(work) + extrinsic);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  r = RunForestinv("--quiet segment --work " + Quote(work) + extrinsic + " --set segment.method=network --set " +
                   Quote("segment.model=" + model) + " --set segment.write_scan_labels=true");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto manifest = nlohmann::json::parse(testing::ReadFile(work + "/manifest.json"));
  const auto& metrics = manifest["stages"]["segment"]["metrics"];
  EXPECT_EQ(metrics["labels_from"], "range-image network");
  EXPECT_GT(metrics["network"]["scans_labelled"].get<int>(), 10);
  EXPECT_EQ(metrics["network"]["model"], model);
  EXPECT_LT(metrics["network"]["map_points_unvoted"].get<int64_t>(), metrics["points"].get<int64_t>() / 100);
  // Every labelled scan written for debugging, as a folder of labelled scans
  // that evaluate segmentation (and train-seg) read.
  size_t scan_files = 0;
  for (const auto& e : std::filesystem::directory_iterator(work + "/segment/scans")) {
    scan_files += e.path().extension() == ".pcd";
  }
  EXPECT_EQ(scan_files, metrics["network"]["scans_labelled"].get<size_t>());
  r = RunForestinv("evaluate segmentation " + Quote(work + "/segment/scans") + " --model " + Quote(model) + " --json");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  // The network scored against its own labels: the same every time.
  EXPECT_GT(nlohmann::json::parse(r.output.substr(r.output.find('{')))["network"]["overall_accuracy"].get<double>(),
            0.99);
  // A model for another sensor is refused, naming both.
  r = RunForestinv("--quiet segment --work " + Quote(work) + extrinsic +
                   " --set segment.method=network --set segment.sensor=vlp16 --set " + Quote("segment.model=" + model));
  EXPECT_NE(r.exit_code, 0);
  EXPECT_THAT(r.output, HasSubstr("model is for sensor mid360, but the log's sensor is vlp16"));

  r = RunForestinv("evaluate segmentation " + Quote(dir / "sim") + " --model " + Quote(model) + " --json");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto json = nlohmann::json::parse(r.output.substr(r.output.find('{')));
  EXPECT_GT(json["scans"].get<int>(), 10);
  EXPECT_GT(json["network"]["evaluated_points"].get<int64_t>(), 10000);
  EXPECT_TRUE(json["network"]["miou"].is_number());
  // The confusion matrix holds every evaluated point.
  int64_t confused = 0;
  for (const auto& [truth, row] : json["network"]["confusion"].items()) {
    for (const auto& [as, count] : row.items()) confused += count.get<int64_t>();
  }
  EXPECT_EQ(confused, json["network"]["evaluated_points"].get<int64_t>());

  // The truth map with each segmenter's classes: as many points, and the
  // network field agrees with the truth exactly as often as its score says.
  const std::string labelled = dir / "labelled.pcd";
  r = RunForestinv("evaluate segmentation " + Quote(dir / "sim") + " --model " + Quote(model) + " --map --json" +
                   " --write-map " + Quote(labelled));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto fused = nlohmann::json::parse(r.output.substr(r.output.find('{')));
  const PointCloud map = io::ReadPointCloud(labelled);
  EXPECT_EQ(map.size(), io::ReadPointCloud(dir / "sim/truth_map.pcd").size());
  ASSERT_TRUE(map.HasField("network") && map.HasField("geometric") && map.HasField("label"));
  const auto& truth = map.Field("label");
  for (const char* field : {"network", "geometric"}) {
    const auto& predicted = map.Field(field);
    size_t agree = 0, scored = 0;  // unlabelled truth is not scored
    for (size_t i = 0; i < map.size(); ++i) {
      if (truth[i] == 0) continue;
      ++scored;
      agree += truth[i] == predicted[i];
    }
    const std::string key = std::string(field) == "network" ? "network_fused_on_truth_map" : "geometric_on_truth_map";
    EXPECT_NEAR(double(agree) / double(scored), fused[key]["overall_accuracy"].get<double>(), 1e-9) << field;
  }
}

TEST(TrainSegTest, BadSourcesAndModelsAreOneLineErrors) {
  testing::ScratchDir dir;
  auto r = RunForestinv("train-seg " + Quote(dir.path().string()) + " --out " + Quote(dir / "m.pt"));
  EXPECT_NE(r.exit_code, 0);
  EXPECT_THAT(r.output, HasSubstr("not a labelled source"));
  EXPECT_FALSE(fs::exists(dir / "m.pt"));
  testing::WriteFile(dir / "junk.pt", "not a model");
  r = RunForestinv("evaluate segmentation " + Quote(dir.path().string()) + " --model " + Quote(dir / "junk.pt"));
  EXPECT_NE(r.exit_code, 0);
  EXPECT_THAT(r.output, HasSubstr("junk.pt: not a forestinv range-image model"));
  r = RunForestinv("train-seg x --out m.pt --set train.cols=100");
  EXPECT_NE(r.exit_code, 0);
  EXPECT_THAT(r.output, HasSubstr("train.cols"));
  // A labelled map that could not be written is refused before the evaluation runs.
  r = RunForestinv("evaluate segmentation " + Quote(dir.path().string()) + " --write-map " + Quote(dir / "map.xyz"));
  EXPECT_NE(r.exit_code, 0);
  EXPECT_THAT(r.output, HasSubstr("map.xyz: --write-map takes a .pcd, .las or .ply file"));
  r = RunForestinv("evaluate segmentation " + Quote(dir.path().string()) + " --write-map " + Quote(dir / "no/map.pcd"));
  EXPECT_NE(r.exit_code, 0);
  EXPECT_THAT(r.output, HasSubstr("does not exist"));
}

}  // namespace
}  // namespace forestinv::e2e
