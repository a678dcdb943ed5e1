// The odometry stage on a short simulated survey: it writes its declared
// outputs, the trajectory file reads back as the poses it estimated, the map
// has its fields, the diagnostics have a row per scan, and its metrics and
// params are what the manifest needs.
#include "forestinv/pipeline/stages/odometry_stage.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <set>

#include "forestinv/config/sectioned_config.hpp"
#include "forestinv/core/error.hpp"
#include "forestinv/io/cloud_file.hpp"
#include "forestinv/io/tum.hpp"
#include "forestinv/pipeline/simulate.hpp"
#include "odometry/trajectory_alignment.hpp"
#include "support/test_support.hpp"

namespace forestinv::pipeline {
namespace {

TEST(OdometryStage, WritesItsOutputsFromASurveyLog) {
  ::forestinv::testing::ScratchDir dir;
  const std::string survey = dir / "sim";
  Simulate(config::ResolveSections<config::SimConfig>(
               FindSimPreset("paper-birch-25m"),
               {"run.seed=5", "run.threads=2", "platform.duration_s=8", "sensor.points_per_second=30000",
                "gnss.enabled=true"}),
           survey, false);
  const auto stage = MakeOdometryStage();
  EXPECT_EQ(stage->Name(), "odometry");
  EXPECT_FALSE(stage->AppliesTo(InputKind::kMap));
  ASSERT_EQ(stage->Inputs(InputKind::kSurveyLog), std::vector<std::string>{kLogInput});

  config::Config config;
  config.input.imu_from_lidar_xyz_qxyzw = {0, 0, 0.1, 0, 0, 0, 1};  // the simulator's default
  const nlohmann::json params = stage->Params(config);
  EXPECT_TRUE(params.contains("odometry"));
  EXPECT_TRUE(params.contains("input"));
  EXPECT_FALSE(params.dump().find("threads") != std::string::npos);

  StageContext context;
  context.config = &config;
  context.work_dir = dir / "work";
  context.out_dir = dir / "work/.tmp/odometry";
  context.log_path = survey + "/survey.bag";
  std::filesystem::create_directories(context.out_dir);
  const StageResult result = stage->Run(context);

  for (const auto& output : stage->Outputs()) {
    const std::string name = std::filesystem::path(output).filename().string();
    EXPECT_TRUE(std::filesystem::exists(context.OutputPath(name))) << output;
  }
  const auto trajectory = io::ReadTum(context.OutputPath("trajectory.tum"));
  ASSERT_EQ(static_cast<size_t>(result.metrics["scans"].get<int64_t>()), trajectory.size());
  ASSERT_GE(trajectory.size(), 60u);
  const auto truth = io::ReadTum(survey + "/trajectory.tum");
  const auto ate = odometry::testing::ComputeAte(trajectory, truth);
  EXPECT_LT(ate.rmse_m, 0.03) << ate.rmse_m;

  const PointCloud map = io::ReadPointCloud(context.OutputPath("map.pcd"));
  EXPECT_GT(map.size(), 10000u);
  EXPECT_TRUE(map.HasField("intensity"));
  EXPECT_TRUE(map.HasField("scan_index"));
  // Each point's time lies within its scan's sweep (the simulator's MID360:
  // 0.1 s before the scan's stamp in the trajectory), and its Livox line.
  ASSERT_TRUE(map.HasField("gps_time"));
  ASSERT_TRUE(map.HasField("ring"));
  size_t outside = 0;
  std::set<int> lines;
  for (size_t i = 0; i < map.size(); ++i) {
    const size_t scan = static_cast<size_t>(map.Field("scan_index")[i]);
    ASSERT_LT(scan, trajectory.size());
    const double end_s = static_cast<double>(trajectory[scan].stamp_ns) * 1e-9;
    const double t = map.Field("gps_time")[i];
    if (!(t > end_s - 0.1 - 1e-4 && t <= end_s + 1e-4)) ++outside;
    lines.insert(static_cast<int>(map.Field("ring")[i]));
  }
  EXPECT_EQ(outside, 0u);
  EXPECT_EQ(lines, (std::set<int>{0, 1, 2, 3}));
  // The same map as LAS, its time as the LAS GPS time.
  const PointCloud las = io::ReadPointCloud(context.OutputPath("map.las"));
  ASSERT_EQ(las.size(), map.size());
  ASSERT_TRUE(las.HasField("gps_time"));
  ASSERT_TRUE(las.HasField("scan_index"));
  for (size_t i = 0; i < map.size(); i += 97) {
    EXPECT_NEAR((las.xyz[i] - map.xyz[i]).norm(), 0.0, 1e-3) << i;
    EXPECT_NEAR(las.Field("gps_time")[i], map.Field("gps_time")[i], 1e-6) << i;
    EXPECT_EQ(las.Field("scan_index")[i], map.Field("scan_index")[i]) << i;
  }

  std::ifstream csv(context.OutputPath("diagnostics.csv"));
  std::string line;
  size_t rows = 0;
  std::getline(csv, line);
  EXPECT_EQ(line.rfind("scan_index,stamp_s,", 0), 0u) << line;
  EXPECT_EQ(line.substr(line.size() - std::string(",map_points,output_map_voxels").size()),
            ",map_points,output_map_voxels")
      << line;
  size_t voxels = 0;
  while (std::getline(csv, line)) {
    ++rows;
    // The output map only gains voxels; it drops the rarely-hit ones when written.
    const size_t now = std::stoul(line.substr(line.rfind(',') + 1));
    EXPECT_GE(now, voxels) << line;
    voxels = now;
  }
  EXPECT_EQ(rows, trajectory.size());
  EXPECT_EQ(voxels, map.size() + result.metrics["map_rarely_hit_voxels_dropped"].get<size_t>());
  for (const char* key : {"distance_m", "ms_per_scan_median", "ms_per_scan_p95", "keyframes", "map_points"}) {
    EXPECT_TRUE(result.metrics.contains(key)) << key;
  }
  // The keyframe clouds went to an unnamed spill file in the stage's folder:
  // nothing is left there but the outputs.
  EXPECT_TRUE(result.metrics["keyframe_clouds_spilled"].get<bool>());
  EXPECT_GT(result.metrics["keyframe_clouds_mb"].get<double>(), 0.0);
  size_t files = 0;
  for (const auto& entry : std::filesystem::directory_iterator(context.out_dir)) {
    ++files;
    const std::string name = entry.path().filename().string();
    bool output = false;
    for (const auto& o : stage->Outputs()) output = output || std::filesystem::path(o).filename().string() == name;
    EXPECT_TRUE(output) << "left in the stage folder: " << name;
  }
  EXPECT_EQ(files, stage->Outputs().size());

  // 8 s at 0.5 m/s is too little path to find the heading from 5 Hz fixes:
  // the georeference says so, and so does a warning.
  const auto georeference = nlohmann::json::parse(::forestinv::testing::ReadFile(context.OutputPath("georeference.json")));
  EXPECT_FALSE(georeference["georeferenced"].get<bool>());
  EXPECT_EQ(georeference["gnss_topic"], "/gnss/fix");
  EXPECT_GE(georeference["fixes"].get<int>(), 40);
  EXPECT_NE(georeference["reason"].get<std::string>().find("gnss_min_extent_m"), std::string::npos)
      << georeference.dump();
  EXPECT_EQ(result.metrics["gnss_fixes"], georeference["fixes"]);
  EXPECT_FALSE(result.metrics["georeferenced"].get<bool>());
  bool warned = false;
  for (const auto& w : result.warnings) warned = warned || w.find("GNSS") != std::string::npos;
  EXPECT_TRUE(warned);
}

// odometry.scan_labels = network: the stage labels every other scan
// (scan_labels_stride 2) with the segmentation model as it reads it, the
// scans between take their foliage from those, and the foliage is left out of
// registration; a label log that does not exist is a one-line error.
TEST(OdometryStage, LabelsEachScanWithTheNetworkForSemanticFeedback) {
  ::forestinv::testing::ScratchDir dir;
  const std::string survey = dir / "sim";
  Simulate(config::ResolveSections<config::SimConfig>(
               FindSimPreset("paper-birch-25m"),
               {"run.seed=5", "run.threads=2", "platform.duration_s=8", "sensor.points_per_second=60000",
                "scene.wind_sway_m=0.3"}),
           survey, false);
  const auto stage = MakeOdometryStage();
  config::Config config;
  config.input.imu_from_lidar_xyz_qxyzw = {0, 0, 0.1, 0, 0, 0, 1};
  config.odometry.scan_labels = "network";
  config.odometry.scan_labels_stride = 2;
  config.segment.model = std::string(FORESTINV_SOURCE_DIR) + "/models/mid360.pt";
  StageContext context;
  context.config = &config;
  context.threads = 2;
  context.work_dir = dir / "work";
  context.out_dir = dir / "work/.tmp/odometry";
  context.log_path = survey + "/survey.bag";
  std::filesystem::create_directories(context.out_dir);
  const StageResult result = stage->Run(context);
  const auto scans = result.metrics["scans"].get<size_t>();
  const auto labelled = result.metrics["scans_labelled"].get<size_t>();
  const auto unlabelled = result.metrics["scans_unlabelled"].get<size_t>();
  EXPECT_GE(labelled + unlabelled, scans);
  EXPECT_LE(labelled, unlabelled + 1);
  EXPECT_GE(labelled + 1, unlabelled);
  EXPECT_GE(result.metrics["scans_labels_transferred"].get<size_t>() + 2, unlabelled);
  // Foliage is most of what a MID360 sees under a canopy.
  EXPECT_GT(result.metrics["foliage_points_not_registered"].get<double>(), 0.2 * scans * 4000);
  EXPECT_GT(result.metrics["network_ms_per_scan_median"].get<double>(), 0.0);
  const auto ate = odometry::testing::ComputeAte(io::ReadTum(context.OutputPath("trajectory.tum")),
                                                 io::ReadTum(survey + "/trajectory.tum"));
  EXPECT_LT(ate.rmse_m, 0.01) << ate.rmse_m;

  config.odometry.scan_labels = dir / "no_such_labels.bag";
  try {
    stage->Run(context);
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_EQ(std::string(e.what()), "odometry.scan_labels: " + config.odometry.scan_labels + ": no such file");
  }
}

}  // namespace
}  // namespace forestinv::pipeline
