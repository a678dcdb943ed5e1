// `forestinv simulate` end to end at library level: a tiny survey, read back
// through the project's own reader, checked against the simulator's truth.
#include "forestinv/pipeline/simulate.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "forestinv/config/sectioned_config.hpp"
#include "forestinv/core/error.hpp"
#include "forestinv/core/geodesy.hpp"
#include "forestinv/io/cloud_file.hpp"
#include "forestinv/io/csv_reader.hpp"
#include "forestinv/io/geotiff.hpp"
#include "forestinv/io/survey_reader.hpp"
#include "forestinv/io/tum.hpp"
#include "forestinv/pipeline/sim_truth_writer.hpp"
#include "support/test_support.hpp"

namespace forestinv::pipeline {
namespace {

using ::forestinv::testing::ReadFile;
using ::forestinv::testing::ScratchDir;
using ::testing::HasSubstr;

// A 12 × 12 m plot and 3 s of MID360 at a quarter of its point rate: enough
// frames to check timing and truth, quick enough for every CI run.
config::SimConfig TinyConfig() {
  return config::ResolveSections<config::SimConfig>(
      FindSimPreset("demo-small"),
      {"scene.plot_size_x_m=12", "scene.plot_size_y_m=12", "scene.margin_m=4", "platform.duration_s=3",
       "platform.still_start_s=1", "sensor.points_per_second=50000", "run.threads=2"});
}

class SimulateTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new ScratchDir();
    result_ = Simulate(TinyConfig(), (dir_->path() / "sim").string(), false);
  }
  static void TearDownTestSuite() { delete dir_; }
  static std::string Out(const std::string& name) { return (dir_->path() / "sim" / name).string(); }

  static ScratchDir* dir_;
  static SimulateResult result_;
};
ScratchDir* SimulateTest::dir_ = nullptr;
SimulateResult SimulateTest::result_;

TEST_F(SimulateTest, WritesEveryProductAndNoTemporaryFolder) {
  for (const char* f : {"survey.bag", "truth_labels.bag", "trees.csv", "saplings.csv", "trajectory.tum",
                        "dem.tif", "truth_map.pcd", "sim_config.json"}) {
    EXPECT_TRUE(std::filesystem::exists(Out(f))) << f;
  }
  int entries = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir_->path())) {
    ++entries;
    EXPECT_EQ(e.path().filename(), "sim");
  }
  EXPECT_EQ(entries, 1);
  EXPECT_EQ(result_.frames, 30);
  EXPECT_GT(result_.points, 10000);
}

TEST_F(SimulateTest, BagReadsBackWithLivoxConventionAndGUnitImu) {
  const auto reader = io::OpenSurvey(Out("survey.bag"), config::InputOptions());
  const io::LogSummary& s = reader->Summary();
  EXPECT_EQ(s.lidar_topic, "/livox/lidar");
  EXPECT_EQ(s.imu_topic, "/livox/imu");
  EXPECT_EQ(s.imu_accel_unit, "g");
  EXPECT_THAT(s.point_time_convention, HasSubstr("livox"));
  io::LogMessage m;
  int scans = 0, imu = 0;
  int64_t last_imu_ns = 0;
  while (reader->Next(&m)) {
    if (m.kind == io::LogMessage::Kind::kImu) {
      ++imu;
      if (last_imu_ns != 0) {
        EXPECT_NEAR((m.stamp_ns - last_imu_ns) * 1e-9, 0.005, 1e-6);
      }
      last_imu_ns = m.stamp_ns;
      // At rest and level-ish, the accelerometer reads about +1 g.
      if (imu == 1) {
        EXPECT_NEAR(m.imu.accel_m_s2.norm(), 9.81, 0.2);
      }
    } else if (m.kind == io::LogMessage::Kind::kScan) {
      ++scans;
      ASSERT_TRUE(m.scan.has_point_time);
      const auto& t = m.scan.cloud.Field(fields::kTimeOffsetNs);
      const auto [lo, hi] = std::minmax_element(t.begin(), t.end());
      // Per-point time spans the 0.1 s sweep.
      EXPECT_GE(*lo, 0);
      EXPECT_LT(*hi, 1e8);
      EXPECT_GT(*hi - *lo, 0.08e9);
    }
  }
  EXPECT_EQ(scans, 30);
  EXPECT_EQ(imu, 601);
}

// Saplings are listed apart from the inventory trees: ids −1, −2, ..., thin
// (the scene builds them 1–5 cm), each on its own stem of the truth map.
TEST_F(SimulateTest, SaplingsAreListedApartFromTheInventory) {
  const auto saplings = ReadTruthTrees(Out("saplings.csv"));
  const auto trees = ReadTruthTrees(Out("trees.csv"));
  ASSERT_FALSE(saplings.empty());
  const PointCloud map = io::ReadPointCloud(Out("truth_map.pcd"));
  const auto& label = map.Field("label");
  for (size_t k = 0; k < saplings.size(); ++k) {
    const auto& s = saplings[k];
    EXPECT_EQ(s.tree_id, -static_cast<int32_t>(k + 1));
    EXPECT_TRUE(s.sapling);
    EXPECT_GT(s.dbh_cm, 0.5);
    EXPECT_LT(s.dbh_cm, 7.0);
    for (const auto& t : trees) {
      EXPECT_GT(std::hypot(t.x_m - s.x_m, t.y_m - s.y_m), 0.3) << "sapling " << s.tree_id << ", tree " << t.tree_id;
    }
    // Trunk returns near its breast-height centre, if the survey saw it.
    for (size_t i = 0; i < map.size(); ++i) {
      if (label[i] != static_cast<double>(SemanticClass::kTrunk)) continue;
      const Eigen::Vector3d d = map.xyz[i] - s.breast_height_centre_m;
      if (std::abs(d.z()) > 0.05 || d.head<2>().norm() > 0.1) continue;
      EXPECT_NEAR(d.head<2>().norm(), s.dbh_cm / 200.0, 0.03) << "sapling " << s.tree_id;
    }
  }
  for (const auto& t : trees) EXPECT_FALSE(t.sapling);
}

TEST_F(SimulateTest, TruthFilesAgreeWithEachOther) {
  const auto trees = ReadTruthTrees(Out("trees.csv"));
  ASSERT_FALSE(trees.empty());
  // Latitude and longitude are the breast-height centre in the ENU frame at
  // the default gnss.origin_* (to a millimetre: read back at height 0, not
  // the stem's, the ellipsoid normal leans by ~0.3 mm over the plot).
  const io::CsvTable table = io::CsvTable::Read(Out("trees.csv"));
  const auto lat = table.Doubles("latitude_deg"), lon = table.Doubles("longitude_deg");
  const config::GnssSimOptions gnss;
  const LocalTangentFrame world({gnss.origin_latitude_deg, gnss.origin_longitude_deg, gnss.origin_altitude_m});
  for (size_t k = 0; k < trees.size(); ++k) {
    const Eigen::Vector3d enu = world.EnuFromGeodetic({lat[k], lon[k], 0.0});
    const Eigen::Vector3d bh = trees[k].breast_height_centre_m;
    EXPECT_LT((enu.head<2>() - bh.head<2>()).norm(), 1e-3) << trees[k].tree_id;
  }
  const PointCloud map = io::ReadPointCloud(Out("truth_map.pcd"));
  const auto& label = map.Field("label");
  const auto& tree_id = map.Field("tree_id");
  const Raster dem = io::ReadGeoTiff(Out("dem.tif"));
  int checked = 0;
  for (const auto& t : trees) {
    EXPECT_GE(t.dbh_cm, 12.0);
    EXPECT_LE(t.dbh_cm, 35.0);
    EXPECT_NEAR(dem.Sample(t.x_m, t.y_m), t.z_base_m, 0.05) << "tree " << t.tree_id;
    // Every trunk return of this tree near breast height lies on its stem:
    // within DBH/2 (plus bark, ellipticity and noise) of the breast-height centre.
    for (size_t i = 0; i < map.size(); ++i) {
      if (tree_id[i] != t.tree_id || label[i] != static_cast<double>(SemanticClass::kTrunk)) continue;
      const Eigen::Vector3d d = map.xyz[i] - t.breast_height_centre_m;
      if (std::abs(d.z()) > 0.05) continue;
      EXPECT_NEAR(d.head<2>().norm(), t.dbh_cm / 200.0, 0.035) << "tree " << t.tree_id;
      ++checked;
    }
  }
  EXPECT_GT(checked, 20);
  // Ground returns lie on the true DEM, but for the few mixed edge echoes
  // (a beam split between a grass tuft or rock and the soil behind it).
  size_t ground = 0, off_dem = 0;
  for (size_t i = 0; i < map.size(); ++i) {
    if (label[i] != static_cast<double>(SemanticClass::kGround)) continue;
    const double z = dem.Sample(map.xyz[i].x(), map.xyz[i].y());
    if (std::isnan(z)) continue;
    ++ground;
    off_dem += std::abs(map.xyz[i].z() - z) > 0.12 ? 1 : 0;
  }
  EXPECT_GT(ground, 1000u);
  EXPECT_LT(off_dem, ground / 200) << off_dem << " of " << ground;
  const auto poses = io::ReadTum(Out("trajectory.tum"));
  EXPECT_EQ(poses.size(), 601u);
}

TEST_F(SimulateTest, SameSeedSameBytesForAnyThreadCount) {
  ScratchDir other;
  config::SimConfig config = TinyConfig();
  config.run.threads = 1;
  Simulate(config, (other.path() / "sim").string(), false);
  for (const char* f : {"survey.bag", "truth_labels.bag", "trees.csv", "trajectory.tum", "truth_map.pcd"}) {
    EXPECT_EQ(ReadFile((other.path() / "sim" / f).string()), ReadFile(Out(f))) << f;
  }
}

TEST_F(SimulateTest, RefusesToOverwriteAnExistingFolder) {
  EXPECT_THROW(Simulate(TinyConfig(), Out(""), false), Error);
}

TEST(SimulatePresetTest, EveryPresetResolvesAndUnknownOnesAreListed) {
  int presets = 0;
  for (const auto& e : std::filesystem::directory_iterator(std::string(FORESTINV_SOURCE_DIR) + "/configs/sim")) {
    if (e.path().extension() != ".json") continue;
    ++presets;
    EXPECT_NO_THROW(config::ResolveSections<config::SimConfig>(e.path().string(), {})) << e.path();
  }
  EXPECT_GE(presets, 5);
  try {
    FindSimPreset("paper-brich-25m");
    FAIL();
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("paper-birch-25m"));
  }
  EXPECT_THROW(config::ResolveSections<config::SimConfig>("", {"scene.slope_deg=45"}), Error);
  EXPECT_THROW(config::ResolveSections<config::SimConfig>("", {"sensor.model=hdl64"}), Error);
}

}  // namespace
}  // namespace forestinv::pipeline
