#include "forestinv/pipeline/labelled_scans.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "forestinv/config/sectioned_config.hpp"
#include "forestinv/core/log_messages.hpp"
#include "forestinv/core/semantic_class.hpp"
#include "forestinv/io/cloud_file.hpp"
#include "forestinv/pipeline/simulate.hpp"
#include "support/test_support.hpp"

namespace forestinv::pipeline {
namespace {

namespace fs = std::filesystem;
using forestinv::testing::ErrorOf;
using forestinv::testing::ScratchDir;

TEST(LabelledScansTest, SimulatedScansComeWithTheirOwnTruthLabels) {
  ScratchDir dir;
  Simulate(config::ResolveSections<config::SimConfig>(
               FindSimPreset("demo-small"),
               {"scene.plot_size_x_m=12", "scene.plot_size_y_m=12", "scene.margin_m=4", "platform.duration_s=2",
                "platform.still_start_s=1", "sensor.points_per_second=40000", "run.write_truth_map=false"}),
           dir / "sim", false);
  EXPECT_EQ(LabelledSourceKind(dir / "sim"), "simulated");
  const config::InputOptions input;
  const size_t total = CountLabelledScans(dir / "sim", input);
  ASSERT_GE(total, 15u);
  size_t scans = 0, trunk = 0, ground = 0, points = 0;
  double ground_z = 0;
  ReadLabelledScans(dir / "sim", input, 2, {}, [&](const LabelledScan& s) {
    ASSERT_EQ(s.label.size(), s.scan.size());
    EXPECT_TRUE(s.scan.HasField("intensity"));
    for (size_t i = 0; i < s.label.size(); ++i) {
      trunk += s.label[i] == static_cast<uint8_t>(SemanticClass::kTrunk);
      ground += s.label[i] == static_cast<uint8_t>(SemanticClass::kGround);
      if (s.label[i] == static_cast<uint8_t>(SemanticClass::kGround)) ground_z += s.scan.xyz[i].z();
    }
    points += s.scan.size();
    ++scans;
  });
  EXPECT_EQ(scans, (total + 1) / 2);
  EXPECT_GT(trunk, points / 100);
  EXPECT_GT(ground, points / 10);
  // Ground lies below the sensor on its mast, on average (terrain far off may rise above it).
  EXPECT_LT(ground_z / double(ground), -0.3);

  // Labels of another survey do not fit this one's scans.
  ScratchDir other;
  Simulate(config::ResolveSections<config::SimConfig>(
               FindSimPreset("demo-small"),
               {"scene.plot_size_x_m=12", "scene.plot_size_y_m=12", "scene.margin_m=4", "platform.duration_s=2",
                "platform.still_start_s=1", "sensor.points_per_second=30000", "run.write_truth_map=false"}),
           other / "sim", false);
  fs::copy_file(other / "sim/truth_labels.bag", dir / "sim/truth_labels.bag", fs::copy_options::overwrite_existing);
  EXPECT_NE(ErrorOf([&] { ReadLabelledScans(dir / "sim", input, 1, {}, [](const LabelledScan&) {}); })
                .find("do not match"),
            std::string::npos);
}

TEST(LabelledScansTest, SemanticKittiScansMapTheirClasses) {
  ScratchDir dir;
  fs::create_directories(dir.path() / "seq/velodyne");
  fs::create_directories(dir.path() / "seq/labels");
  const float xyzi[] = {1, 2, 3, 0.5f, 4, 5, 6, 0.25f, 7, 8, 9, 0};
  std::ofstream(dir / "seq/velodyne/000000.bin", std::ios::binary).write(reinterpret_cast<const char*>(xyzi), sizeof xyzi);
  // road (40), trunk (71) with an instance id in the upper bits, car (10).
  const uint32_t raw[] = {40, 71 | (7u << 16), 10};
  std::ofstream(dir / "seq/labels/000000.label", std::ios::binary).write(reinterpret_cast<const char*>(raw), sizeof raw);
  EXPECT_EQ(LabelledSourceKind(dir / "seq"), "semantickitti");
  std::vector<LabelledScan> scans;
  ReadLabelledScans(dir / "seq", {}, 1, ParseKittiClassMap("10:unlabelled"),
                    [&](const LabelledScan& s) { scans.push_back(s); });
  ASSERT_EQ(scans.size(), 1u);
  EXPECT_EQ(scans[0].scan.xyz[1], Eigen::Vector3d(4, 5, 6));
  EXPECT_FLOAT_EQ(scans[0].scan.Field("intensity")[0], 0.5f);
  EXPECT_EQ(scans[0].label, (std::vector<uint8_t>{1, 2, 0}));

  std::ofstream(dir / "seq/labels/000000.label", std::ios::binary).write(reinterpret_cast<const char*>(raw), 8);
  EXPECT_NE(ErrorOf([&] { ReadLabelledScans(dir / "seq", {}, 1, {}, [](const LabelledScan&) {}); })
                .find("2 labels for 3 points"),
            std::string::npos);
}

TEST(LabelledScansTest, FoldersOfLabelledCloudsAreScansInNameOrder) {
  ScratchDir dir;
  fs::create_directories(dir.path() / "scans");
  auto cloud = [](std::initializer_list<Eigen::Vector3d> xyz) {
    PointCloud c;
    c.xyz = xyz;
    auto& intensity = c.AddField(fields::kIntensity, FieldType::kFloat32);
    for (size_t i = 0; i < c.size(); ++i) intensity[i] = 0.1 * static_cast<double>(i + 1);
    return c;
  };
  PointCloud a = cloud({{1, 0, -1}, {2, 0, 1}});
  a.AddField("label", FieldType::kUInt8) = {1, 2};
  io::WritePointCloud((dir.path() / "scans/000.pcd").string(), a);
  PointCloud b = cloud({{3, 0, -1}, {4, 0, 0}, {5, 0, 2}});
  b.AddField("classification", FieldType::kUInt8) = {2, 64, 5};  // LAS: ground, trunk, high vegetation
  io::WritePointCloud((dir.path() / "scans/001.las").string(), b);
  std::ofstream(dir / "scans/notes.txt") << "not a scan";
  EXPECT_EQ(LabelledSourceKind(dir / "scans"), "clouds");
  EXPECT_EQ(CountLabelledScans(dir / "scans", {}), 2u);
  std::vector<LabelledScan> scans;
  ReadLabelledScans(dir / "scans", {}, 1, {}, [&](const LabelledScan& s) { scans.push_back(s); });
  ASSERT_EQ(scans.size(), 2u);
  EXPECT_EQ(scans[0].label, (std::vector<uint8_t>{1, 2}));
  EXPECT_EQ(scans[1].label, (std::vector<uint8_t>{1, 2, 3}));
  EXPECT_NEAR(scans[1].scan.xyz[2].x(), 5, 1e-3);
  EXPECT_TRUE(scans[1].scan.HasField("intensity"));
  EXPECT_FALSE(scans[0].scan.HasField("label"));  // the answer is not an input channel
  scans.clear();
  ReadLabelledScans(dir / "scans", {}, 2, {}, [&](const LabelledScan& s) { scans.push_back(s); });
  EXPECT_EQ(scans.size(), 1u);

  // A scan without labels, or with a label outside our classes, names its file.
  io::WritePointCloud((dir.path() / "scans/002.pcd").string(), cloud({{1, 1, 1}}));
  std::string e = ErrorOf([&] { ReadLabelledScans(dir / "scans", {}, 1, {}, [](const LabelledScan&) {}); });
  EXPECT_NE(e.find("002.pcd: no labels"), std::string::npos) << e;
  PointCloud bad = cloud({{1, 1, 1}});
  bad.AddField("label", FieldType::kUInt8) = {9};
  io::WritePointCloud((dir.path() / "scans/002.pcd").string(), bad);
  e = ErrorOf([&] { ReadLabelledScans(dir / "scans", {}, 1, {}, [](const LabelledScan&) {}); });
  EXPECT_NE(e.find("002.pcd"), std::string::npos) << e;
  EXPECT_NE(e.find("not a class"), std::string::npos) << e;
}

TEST(LabelledScansTest, BadSourcesAndClassMapsAreClearErrors) {
  ScratchDir dir;
  EXPECT_NE(ErrorOf([&] { LabelledSourceKind(dir.path().string()); }).find("not a labelled source"),
            std::string::npos);
  EXPECT_NE(ErrorOf([&] { ParseKittiClassMap("40=ground"); }).find("expected id:class"), std::string::npos);
  EXPECT_NE(ErrorOf([&] { ParseKittiClassMap("40:tree"); }).find("class must be"), std::string::npos);
  EXPECT_NE(ErrorOf([&] { ParseKittiClassMap("x:ground"); }).find("id must be"), std::string::npos);
}

}  // namespace
}  // namespace forestinv::pipeline
