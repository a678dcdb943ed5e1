// The inventory stages on maps a user may really give them: no ground, no
// trunks, a stem with too few points, labels that are not classes. Each gives
// a clear message or a flagged row, never a crash or a half-written stage.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "forestinv/core/error.hpp"
#include "forestinv/core/semantic_class.hpp"
#include "forestinv/io/crs.hpp"
#include "forestinv/io/geotiff.hpp"
#include "forestinv/io/las.hpp"
#include "forestinv/io/pcd.hpp"
#include "forestinv/pipeline/runner.hpp"
#include "forestinv/pipeline/stages.hpp"
#include "forestinv/pipeline/stages/fit_dbh_stage.hpp"
#include "support/test_support.hpp"

namespace forestinv::pipeline {
namespace {

namespace fs = std::filesystem;
using ::forestinv::testing::ReadFile;
using ::forestinv::testing::ScratchDir;
using ::testing::HasSubstr;

constexpr double kPi = 3.14159265358979323846;

void AddPoint(PointCloud* c, const Eigen::Vector3d& p, SemanticClass label) {
  std::vector<double>& labels = c->AddField("label", FieldType::kUInt8);  // sized to the points so far
  labels.push_back(static_cast<double>(label));
  c->xyz.push_back(p);
}

// A gently sloping 12 × 12 m ground, 5 cm spacing.
void AddGround(PointCloud* c) {
  for (double x = 0; x <= 12.0; x += 0.05) {
    for (double y = 0; y <= 12.0; y += 0.05) AddPoint(c, {x, y, 0.02 * x}, SemanticClass::kGround);
  }
}

// A vertical stem of radius r at (x, y): rings every dz from the ground to 4 m,
// `per_ring` points each (jittered by a few mm, as bark and range noise do),
// none between hidden_from_m and hidden_to_m above the ground (a shrub in front).
void AddStem(PointCloud* c, double x, double y, double r, double dz, int per_ring, double hidden_from_m = 9,
             double hidden_to_m = 9) {
  const double z0 = 0.02 * x;
  int n = 0;
  for (double z = 0.0; z <= 4.0; z += dz) {
    if (z >= hidden_from_m && z <= hidden_to_m) continue;
    for (int k = 0; k < per_ring; ++k, ++n) {
      const double a = 2 * kPi * (k + 0.37 * (n % 7) / 7.0) / per_ring;
      const double rr = r + 0.002 * ((n * 7919) % 5 - 2);
      AddPoint(c, {x + rr * std::cos(a), y + rr * std::sin(a), z0 + z}, SemanticClass::kTrunk);
    }
  }
}

// A crown blob above the stem.
void AddFoliage(PointCloud* c, double x, double y) {
  for (int i = 0; i < 2000; ++i) {
    const double a = 0.7 * i, h = 6.0 + 4.0 * (i % 97) / 97.0, rad = 1.5 * ((i % 31) / 31.0);
    AddPoint(c, {x + rad * std::cos(a), y + rad * std::sin(a), 0.02 * x + h}, SemanticClass::kFoliage);
  }
}

RunReport RunStages(const std::string& work, const std::string& map) {
  RunRequest request;
  request.work_dir = work;
  request.log_path = map;
  return Runner(Stages(), config::ResolveConfig("", {"general.threads=2"})).Run(request);
}

TEST(InventoryBadInputTest, NoGroundPointsIsAClearErrorAndLeavesNoDem) {
  ScratchDir dir;
  PointCloud c;
  AddStem(&c, 6, 6, 0.15, 0.02, 60);
  AddFoliage(&c, 6, 6);
  io::WritePcd(dir / "map.pcd", c);
  try {
    RunStages(dir / "work", dir / "map.pcd");
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("normalize-dem: "));
    EXPECT_THAT(e.what(), HasSubstr("segment/map.pcd: no ground points"));
  }
  EXPECT_TRUE(fs::exists(dir / "work/segment/map.pcd"));  // the stage before is complete
  EXPECT_FALSE(fs::exists(dir / "work/normalize-dem"));   // nothing half-written
}

TEST(InventoryBadInputTest, NoTrunkPointsGivesValidEmptyOutputs) {
  ScratchDir dir;
  PointCloud c;
  AddGround(&c);
  AddFoliage(&c, 6, 6);
  io::WritePcd(dir / "map.pcd", c);
  const RunReport report = RunStages(dir / "work", dir / "map.pcd");
  EXPECT_EQ(report.ran.size(), 5u);
  EXPECT_EQ(ReadFile(dir / "work/report/trees.csv"),
            "tree_id,x_m,y_m,latitude_deg,longitude_deg,z_base_m,dbh_cm,height_m,basal_area_m2,fit_rmse_cm,arc_coverage_deg,n_points,quality,"
            "quality_reason\n");
  const auto summary = nlohmann::json::parse(ReadFile(dir / "work/report/summary.json"));
  EXPECT_EQ(summary["n_trees"], 0);
  const auto geojson = nlohmann::json::parse(ReadFile(dir / "work/report/trees.geojson"));
  EXPECT_TRUE(geojson["features"].empty());
  EXPECT_EQ(io::ReadLas(dir / "work/report/map.las").size(), c.size());
  EXPECT_THAT(ReadFile(dir / "work/report/report.html"), HasSubstr("</html>"));
}

TEST(InventoryBadInputTest, AStemWithTooFewPointsIsAFlaggedRow) {
  ScratchDir dir;
  PointCloud c;
  AddGround(&c);
  AddStem(&c, 3, 3, 0.15, 0.01, 90);  // well sampled: DBH 30 cm
  // Hidden from 1.0 to 1.6 m: the pieces below and above are one stem, with no DBH zone.
  AddStem(&c, 9, 9, 0.10, 0.02, 60, 1.0, 1.6);
  io::WritePcd(dir / "map.pcd", c);
  RunStages(dir / "work", dir / "map.pcd");
  const std::string path = dir / "work/fit-dbh/stems.json";
  const auto fits = StemFitsFromJson(nlohmann::json::parse(ReadFile(path)), path);
  ASSERT_EQ(fits.size(), 2u);
  EXPECT_EQ(fits[0].quality, "ok") << fits[0].reason;
  EXPECT_NEAR(fits[0].dbh_m, 0.30, 0.005);
  EXPECT_NE(fits[1].quality, "ok");
  EXPECT_FALSE(fits[1].reason.empty());
  const std::string csv = ReadFile(dir / "work/report/trees.csv");
  EXPECT_THAT(csv, HasSubstr("\n2,"));  // the flagged tree still has its row
}

TEST(InventoryBadInputTest, LabelsThatAreNotClassesNameTheFile) {
  ScratchDir dir;
  PointCloud c;
  AddGround(&c);
  c.FindField("label")->values[7] = 9;
  io::WritePcd(dir / "map.pcd", c);
  try {
    RunStages(dir / "work", dir / "map.pcd");
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr(dir / "map.pcd"));
    EXPECT_THAT(e.what(), HasSubstr("point 7 has label 9"));
  }
  EXPECT_FALSE(fs::exists(dir / "work/segment"));
}

TEST(InventoryBadInputTest, GroundOnlyLasClassificationFindsTrunksGeometrically) {
  ScratchDir dir;
  PointCloud c;
  AddGround(&c);
  AddStem(&c, 6, 6, 0.15, 0.01, 90);
  // Another tool's classification: ground 2, everything else unclassified 1.
  std::vector<double>& cls = c.AddField("classification", FieldType::kUInt8);
  const auto& label = c.Field("label");
  for (size_t i = 0; i < c.size(); ++i) cls[i] = label[i] == 1 ? 2 : 1;
  c.RemoveField("label");
  io::WriteLas(dir / "map.las", c);
  RunStages(dir / "work", dir / "map.las");
  const auto manifest = nlohmann::json::parse(ReadFile(dir / "work/manifest.json"));
  EXPECT_EQ(manifest["stages"]["segment"]["metrics"]["labels_from"], "geometric segmenter");
  const std::string path = dir / "work/fit-dbh/stems.json";
  const auto fits = StemFitsFromJson(nlohmann::json::parse(ReadFile(path)), path);
  ASSERT_EQ(fits.size(), 1u);
  EXPECT_NEAR(fits[0].dbh_m, 0.30, 0.01) << fits[0].quality << ": " << fits[0].reason;
}

// A georeferenced LAS map (UTM 33N, EPSG:32633, eastings of 5e5 m): its
// coordinate system reaches the DEM GeoTIFF, the LAS map, trees.geojson and
// the manifest, and the tree stays where it is.
TEST(InventoryBadInputTest, GeoreferencedLasKeepsItsCrsThroughTheReport) {
  ScratchDir dir;
  PointCloud local;
  AddGround(&local);
  AddStem(&local, 6, 6, 0.15, 0.01, 90);
  PointCloud c = local;
  for (auto& p : c.xyz) p += Eigen::Vector3d(500000, 5500000, 300);
  std::vector<double>& cls = c.AddField("classification", FieldType::kUInt8);
  const auto& label = c.Field("label");
  for (size_t i = 0; i < c.size(); ++i) cls[i] = label[i] == 1 ? 2 : 64;  // ground, trunk (LAS codes)
  c.RemoveField("label");
  const std::string utm33 = io::CrsWktOfEpsg(32633);
  ASSERT_FALSE(utm33.empty()) << "GDAL does not know EPSG:32633";
  io::WriteLas(dir / "map.las", c, utm33);
  RunStages(dir / "work", dir / "map.las");

  std::string dem_crs;
  io::ReadGeoTiff(dir / "work/normalize-dem/dem.tif", &dem_crs);
  EXPECT_EQ(io::EpsgOfCrsWkt(dem_crs), 32633);
  io::LasHeader las;
  io::ReadLas(dir / "work/report/map.las", &las);
  EXPECT_EQ(io::EpsgOfCrsWkt(las.crs_wkt), 32633);
  EXPECT_THAT(ReadFile(dir / "work/report/trees.geojson"), HasSubstr("urn:ogc:def:crs:EPSG::32633"));
  const auto manifest = nlohmann::json::parse(ReadFile(dir / "work/manifest.json"));
  EXPECT_EQ(manifest["stages"]["normalize-dem"]["metrics"]["crs_epsg"], 32633);
  const std::string path = dir / "work/fit-dbh/stems.json";
  const auto fits = StemFitsFromJson(nlohmann::json::parse(ReadFile(path)), path);
  ASSERT_EQ(fits.size(), 1u);
  EXPECT_NEAR(fits[0].dbh_m, 0.30, 0.01) << fits[0].quality << ": " << fits[0].reason;
  EXPECT_NEAR(fits[0].base_m.x(), 500006, 0.02);
  EXPECT_NEAR(fits[0].base_m.y(), 5500006, 0.02);
}

// A local map (no coordinate system) stays local: no CRS anywhere.
TEST(InventoryBadInputTest, LocalLasMapHasNoCrs) {
  ScratchDir dir;
  PointCloud c;
  AddGround(&c);
  AddStem(&c, 6, 6, 0.15, 0.01, 90);
  io::WriteLas(dir / "map.las", c);
  RunStages(dir / "work", dir / "map.las");
  std::string dem_crs = "x";
  io::ReadGeoTiff(dir / "work/normalize-dem/dem.tif", &dem_crs);
  EXPECT_EQ(dem_crs, "");
  const auto manifest = nlohmann::json::parse(ReadFile(dir / "work/manifest.json"));
  EXPECT_EQ(manifest["stages"]["normalize-dem"]["metrics"]["georeferenced"], false);
}

}  // namespace
}  // namespace forestinv::pipeline
