// trees.csv bytes for a hand-made two-tree table, its locale variant, and
// trees.geojson read back as JSON.
#include "forestinv/report/tree_table.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>

namespace forestinv::report {
namespace {

TreeRow GoodTree() {
  TreeRow r;
  r.tree_id = 7;
  r.x_m = 1.23456;
  r.y_m = -0.0001;  // rounds to zero: written "0.000", not "-0.000"
  r.z_base_m = 100.5;
  r.dbh_cm = 23.456;
  r.height_m = 18.2;
  r.basal_area_m2 = BasalAreaM2(23.456);  // π/4 · 0.23456² = 0.0432113 m²
  r.fit_rmse_cm = 0.512;
  r.arc_coverage_deg = 245.04;
  r.n_points = 812;
  r.quality = "ok";
  return r;
}

TreeRow FailedTree() {
  TreeRow r;
  r.tree_id = 3;
  r.quality = "few_points";
  r.quality_reason = "12 points, \"min_points\" 30";
  return r;
}

TEST(TreeTableTest, BasalArea) {
  EXPECT_NEAR(BasalAreaM2(100), 0.785398163397, 1e-12);  // a 1 m stem: π/4 m²
  EXPECT_NEAR(BasalAreaM2(23.456), 0.0432113452865, 1e-12);
  EXPECT_TRUE(std::isnan(BasalAreaM2(NAN)));
}

TEST(TreeTableTest, Classification) {
  EXPECT_EQ(ClassifyTree(GoodTree()), TreeQuality::kOk);
  EXPECT_EQ(ClassifyTree(FailedTree()), TreeQuality::kFailed);
  TreeRow partial = GoodTree();
  partial.quality = "partial_arc";
  EXPECT_EQ(ClassifyTree(partial), TreeQuality::kFlagged);
  // A flag with a DBH is flagged; "failed" or a DBH that is not > 0 is failed.
  TreeRow failed = GoodTree();
  failed.quality = "failed";
  EXPECT_EQ(ClassifyTree(failed), TreeQuality::kFailed);
  TreeRow zero = GoodTree();
  zero.dbh_cm = 0;
  EXPECT_EQ(ClassifyTree(zero), TreeQuality::kFailed);
  EXPECT_STREQ(TreeQualityName(TreeQuality::kFlagged), "flagged");
}

TEST(TreeTableTest, CsvBytesForTwoTrees) {
  const std::string csv = TreesCsv({GoodTree(), FailedTree()});
  // Ordered by tree_id; unknown values empty; the reason quoted (comma, quotes).
  EXPECT_EQ(csv,
            "tree_id,x_m,y_m,latitude_deg,longitude_deg,z_base_m,dbh_cm,height_m,basal_area_m2,fit_rmse_cm,"
            "arc_coverage_deg,n_points,quality,quality_reason\n"
            "3,,,,,,,,,,,0,few_points,\"12 points, \"\"min_points\"\" 30\"\n"
            "7,1.235,0.000,,,100.500,23.46,18.200,0.04321,0.51,245.0,812,ok,\n");
}

TEST(TreeTableTest, CsvDecimalCommaVariant) {
  const std::string csv = TreesCsv({GoodTree(), FailedTree()}, true);
  EXPECT_EQ(csv,
            "tree_id;x_m;y_m;latitude_deg;longitude_deg;z_base_m;dbh_cm;height_m;basal_area_m2;fit_rmse_cm;"
            "arc_coverage_deg;n_points;quality;quality_reason\n"
            "3;;;;;;;;;;;0;few_points;\"12 points, \"\"min_points\"\" 30\"\n"
            "7;1,235;0,000;;;100,500;23,46;18,200;0,04321;0,51;245,0;812;ok;\n");
}

TEST(TreeTableTest, EmptyTableIsTheHeader) {
  EXPECT_EQ(TreesCsv({}),
            "tree_id,x_m,y_m,latitude_deg,longitude_deg,z_base_m,dbh_cm,height_m,basal_area_m2,fit_rmse_cm,"
            "arc_coverage_deg,n_points,quality,quality_reason\n");
}

TEST(TreeTableTest, EqualIdsKeepTheirOrder) {
  TreeRow a = GoodTree(), b = GoodTree(), c = GoodTree();
  a.tree_id = 2;
  b.tree_id = 1;
  c.tree_id = 2;
  a.quality_reason = "first";
  c.quality_reason = "second";
  const auto sorted = SortedByTreeId({a, b, c});
  EXPECT_EQ(sorted[0].tree_id, 1);
  EXPECT_EQ(sorted[1].quality_reason, "first");
  EXPECT_EQ(sorted[2].quality_reason, "second");
}

TEST(TreeTableTest, GeoJsonPointsWithAttributes) {
  const auto j = nlohmann::json::parse(TreesGeoJson({GoodTree(), FailedTree()}, "EPSG:25832"));
  EXPECT_EQ(j["type"], "FeatureCollection");
  EXPECT_EQ(j["crs"]["properties"]["name"], "EPSG:25832");
  ASSERT_EQ(j["features"].size(), 2u);
  const auto& failed = j["features"][0];
  EXPECT_EQ(failed["type"], "Feature");
  EXPECT_TRUE(failed["geometry"].is_null());  // no position
  EXPECT_EQ(failed["properties"]["tree_id"], 3);
  EXPECT_TRUE(failed["properties"]["dbh_cm"].is_null());
  EXPECT_EQ(failed["properties"]["quality_class"], "failed");
  EXPECT_EQ(failed["properties"]["quality_reason"], "12 points, \"min_points\" 30");
  const auto& good = j["features"][1];
  EXPECT_EQ(good["geometry"]["type"], "Point");
  EXPECT_EQ(good["geometry"]["coordinates"], nlohmann::json::parse("[1.235, 0.0]"));
  EXPECT_EQ(good["properties"]["dbh_cm"], 23.46);
  EXPECT_EQ(good["properties"]["basal_area_m2"], 0.04321);
  EXPECT_EQ(good["properties"]["arc_coverage_deg"], 245.0);
  EXPECT_EQ(good["properties"]["n_points"], 812);
  EXPECT_EQ(good["properties"]["quality"], "ok");
  EXPECT_TRUE(good["properties"]["latitude_deg"].is_null());
  EXPECT_EQ(good["properties"].size(), 15u);  // the 14 CSV columns and quality_class
}

TEST(TreeTableTest, GeoreferencedTreesAreWgs84PointsInCsvAndGeoJson) {
  TreeRow good = GoodTree();
  good.latitude_deg = 61.848312345678;
  good.longitude_deg = -24.295;
  const std::string csv = TreesCsv({good});
  EXPECT_NE(csv.find("\n7,1.235,0.000,61.84831235,-24.29500000,100.500,"), std::string::npos) << csv;
  const auto j = nlohmann::json::parse(TreesGeoJson({good, FailedTree()}));
  EXPECT_FALSE(j.contains("crs"));  // RFC 7946: WGS 84 longitude, latitude
  EXPECT_EQ(j["features"][1]["geometry"]["coordinates"], nlohmann::json::parse("[-24.295, 61.84831235]"));
  EXPECT_EQ(j["features"][1]["properties"]["x_m"], 1.235);
  EXPECT_TRUE(j["features"][0]["geometry"].is_null());
  // A projected CRS named for the map keeps the map coordinates.
  const auto projected = nlohmann::json::parse(TreesGeoJson({good}, "EPSG:25832"));
  EXPECT_EQ(projected["features"][0]["geometry"]["coordinates"], nlohmann::json::parse("[1.235, 0.0]"));
  // A table where some positioned tree lacks them stays in the map frame.
  TreeRow other = GoodTree();
  other.tree_id = 8;
  const auto mixed = nlohmann::json::parse(TreesGeoJson({good, other}));
  EXPECT_EQ(mixed["features"][0]["geometry"]["coordinates"], nlohmann::json::parse("[1.235, 0.0]"));
}

TEST(TreeTableTest, GeoJsonHasOneFeatureALine) {
  const std::string text = TreesGeoJson({GoodTree(), FailedTree()});
  EXPECT_EQ(
      text.rfind("{\"type\":\"FeatureCollection\",\"features\":[\n{\"type\":\"Feature\",\"geometry\":null,",
                 0),
      0u);
  EXPECT_EQ(std::count(text.begin(), text.end(), '\n'), 4);
  EXPECT_EQ(text.substr(text.size() - 4), "\n]}\n");
}

TEST(TreeTableTest, GeoJsonWithoutCrsAndTrees) {
  const auto j = nlohmann::json::parse(TreesGeoJson({}));
  EXPECT_EQ(j["type"], "FeatureCollection");
  EXPECT_FALSE(j.contains("crs"));
  EXPECT_TRUE(j["features"].is_array());
  EXPECT_TRUE(j["features"].empty());
}

}  // namespace
}  // namespace forestinv::report
