// The stem fit on synthetic stems: DBH along a leaning axis, sloping ground,
// the taper check, every quality flag, errors, and thread-count independence.
#include "forestinv/trees/stem_fit.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <cmath>
#include <cstdio>

#include "forestinv/core/error.hpp"
#include "trees/stem_fit_test_points.hpp"

namespace forestinv::trees {
namespace {

using fit_testing::AddStem;
using fit_testing::AllIndices;
using fit_testing::SyntheticStem;
using ::testing::HasSubstr;

StemFit FitOne(const SyntheticStem& stem, uint64_t seed = 1, const config::FitDbhOptions& options = {}) {
  std::mt19937_64 rng(seed);
  PointCloud cloud;
  AddStem(stem, &rng, &cloud);
  return FitStem(cloud, AllIndices(cloud), 7, options, 1);
}

TEST(StemFitTest, VerticalStemAllRound) {
  SyntheticStem stem;
  stem.base_m = {10, 20, 100};
  const StemFit fit = FitOne(stem);
  EXPECT_TRUE(fit.ok) << fit.quality << ": " << fit.reason;
  EXPECT_EQ(fit.quality, "ok");
  EXPECT_EQ(fit.tree_id, 7);
  EXPECT_NEAR(fit.dbh_m, 0.30, 0.002);
  EXPECT_EQ(fit.slices_used, 5);
  EXPECT_NEAR((fit.base_m - stem.base_m).norm(), 0, 0.01);
  EXPECT_NEAR((fit.breast_height_centre_m - Eigen::Vector3d(10, 20, 101.3)).norm(), 0, 0.005);
  EXPECT_LT(fit.lean_deg, 0.5);
  EXPECT_GT(fit.arc_coverage_deg, 330);   // ~110 random points a slice leave gaps of ~15°
  EXPECT_NEAR(fit.rmse_m, 0.005, 0.001);  // the noise across the surface
  EXPECT_GT(fit.num_inliers, 0.95 * fit.num_points);
  EXPECT_TRUE(std::isnan(fit.height_m));
}

// A stem leaning 8°: slices are cut perpendicular to its axis and breast
// height is 1.3 m along it, so the DBH is the tape's, within 3 mm.
TEST(StemFitTest, LeaningStemMeasuredAlongItsAxis) {
  SyntheticStem stem;
  stem.lean_deg = 8;
  stem.lean_azimuth_deg = 110;
  stem.base_m = {612000.5, 6712000.5, 230};  // georeferenced
  const StemFit fit = FitOne(stem);
  ASSERT_TRUE(fit.ok) << fit.reason;
  EXPECT_NEAR(fit.dbh_m, 0.30, 0.003);
  EXPECT_NEAR(fit.lean_deg, 8, 0.3);
  EXPECT_GT(fit.axis_direction.dot(stem.Direction()), std::cos(0.3 * fit_testing::kStemPi / 180));
  EXPECT_LT((fit.breast_height_centre_m - (stem.base_m + 1.3 * stem.Direction())).norm(), 0.005);
  EXPECT_LT((fit.base_m - stem.base_m).norm(), 0.01);
}

// The same on 100 random stems seen from one side (180°) with 1 cm of
// LiDAR-like noise (along the line of sight): no bias, RMSE within 3 mm.
TEST(StemFitTest, LeaningStemsSeenFromOneSide) {
  double sum = 0, sum_sq = 0, max_abs = 0;
  constexpr int kStems = 100;
  for (int i = 0; i < kStems; ++i) {
    std::mt19937_64 rng(static_cast<uint64_t>(i));
    SyntheticStem stem;
    stem.lean_deg = 8;
    stem.lean_azimuth_deg = 37.0 * i;
    stem.radius_at_bh_m = std::uniform_real_distribution<double>(0.06, 0.20)(rng);
    stem.visible_start_deg = 53.0 * i;
    stem.visible_span_deg = 180;
    stem.noise_m = 0.01;
    stem.range_noise = true;
    const StemFit fit = FitOne(stem, static_cast<uint64_t>(i) + 1000);
    ASSERT_TRUE(fit.ok) << i << " " << fit.quality << ": " << fit.reason;
    const double e = fit.dbh_m - 2 * stem.radius_at_bh_m;
    sum += e;
    sum_sq += e * e;
    max_abs = std::max(max_abs, std::abs(e));
    EXPECT_NEAR(fit.lean_deg, 8, 1.0) << i;
    const Eigen::Vector3d bh = stem.base_m + 1.3 * stem.Direction();
    EXPECT_LT((fit.breast_height_centre_m - bh).norm(), 0.015) << i;
  }
  std::printf(
      "8 deg lean, 180 deg visible, 1 cm noise: DBH bias %+.2f mm, RMSE %.2f mm, max %.2f mm (%d stems)\n",
      sum / kStems * 1e3, std::sqrt(sum_sq / kStems) * 1e3, max_abs * 1e3, kStems);
  EXPECT_LT(std::abs(sum / kStems), 0.001);
  EXPECT_LT(std::sqrt(sum_sq / kStems), 0.003);
}

// Elliptical stems (1 − minor/major = 0.1) seen from one side: a circle takes
// the curvature of the half it sees, several millimetres off the tape's
// diameter either way; the shared-ellipse section fit gets the girth.
TEST(StemFitTest, EllipticalStemsSeenFromOneSide) {
  config::FitDbhOptions circles;
  circles.elliptic_section = false;
  double sum_sq_ellipse = 0, sum_sq_circle = 0, sum_ellipse = 0;
  constexpr int kStems = 60;
  for (int i = 0; i < kStems; ++i) {
    SyntheticStem stem;
    stem.ellipticity = 0.1;
    stem.major_deg = 29.0 * i;
    stem.visible_start_deg = 0;
    stem.visible_span_deg = 180;
    stem.noise_m = 0.008;
    stem.range_noise = true;
    stem.radius_at_bh_m = 0.08 + 0.002 * i;
    const StemFit e = FitOne(stem, static_cast<uint64_t>(i) + 5000);
    const StemFit c = FitOne(stem, static_cast<uint64_t>(i) + 5000, circles);
    ASSERT_FALSE(std::isnan(e.dbh_m)) << i << " " << e.reason;
    sum_ellipse += e.dbh_m - stem.TapeDbh();
    sum_sq_ellipse += std::pow(e.dbh_m - stem.TapeDbh(), 2);
    sum_sq_circle += std::pow(c.dbh_m - stem.TapeDbh(), 2);
  }
  const double rmse_e = std::sqrt(sum_sq_ellipse / kStems), rmse_c = std::sqrt(sum_sq_circle / kStems);
  std::printf(
      "ellipticity 0.1, 180 deg, range noise 8 mm: DBH RMSE %.2f mm (ellipse), %.2f mm (circles); "
      "bias %+.2f mm\n",
      rmse_e * 1e3, rmse_c * 1e3, sum_ellipse / kStems * 1e3);
  // Measured: 4.6 mm against 15.4 mm (the prior, sized for ellipticities
  // around 0.05, shrinks this 0.1 a little towards a circle).
  EXPECT_LT(rmse_e, 0.006);
  EXPECT_LT(rmse_e, 0.4 * rmse_c);
  EXPECT_LT(std::abs(sum_ellipse / kStems), 0.0015);
}

// Slicing a leaning stem horizontally measures an ellipse, 1/cos(lean) wide
// across the lean: the axis is what makes the difference at 20° of lean.
TEST(StemFitTest, VerticalSlicesOfALeaningStemWouldBeTooWide) {
  SyntheticStem stem;
  stem.lean_deg = 20;
  stem.radius_at_bh_m = 0.2;
  stem.noise_m = 0.003;
  const StemFit along = FitOne(stem);
  config::FitDbhOptions vertical;
  vertical.max_lean_deg = 1;  // the axis is not believed: horizontal slices
  const StemFit across = FitOne(stem, 1, vertical);
  EXPECT_NEAR(along.dbh_m, 0.4, 0.003);
  // Least squares on the ellipse would give 2r ≈ a + b = 0.4·(1 + 1/cos 20°)/2
  // = 0.413 m; the robust loss trims its extremes a little.
  EXPECT_GT(across.dbh_m, 0.4 + 0.007);
  EXPECT_THAT(across.reason, HasSubstr("max_lean_deg"));
}

// On a 20° slope breast height is measured from where the axis meets the ground.
TEST(StemFitTest, SlopingGround) {
  SyntheticStem stem;
  stem.ground_slope = {std::tan(20 * fit_testing::kStemPi / 180), 0};
  stem.taper = -0.03;  // a strongly tapering stem: a wrong breast height shows in the DBH
  const StemFit fit = FitOne(stem);
  ASSERT_TRUE(fit.ok) << fit.reason;
  EXPECT_NEAR(fit.base_m.z(), 0, 0.01);
  EXPECT_NEAR(fit.dbh_m, 0.30, 0.002);
}

TEST(StemFitTest, FewPoints) {
  SyntheticStem stem;
  stem.num_points = 60;  // ~2 points per slice
  const StemFit fit = FitOne(stem);
  EXPECT_FALSE(fit.ok);
  EXPECT_EQ(fit.quality, "few_points");
  EXPECT_THAT(fit.reason, HasSubstr("min_points"));
  EXPECT_TRUE(std::isnan(fit.dbh_m));
  // No DBH, but still a place: near the stem, not NaN.
  ASSERT_TRUE(fit.breast_height_centre_m.allFinite());
  EXPECT_LT((fit.breast_height_centre_m - stem.base_m).head<2>().norm(), 0.3);
}

TEST(StemFitTest, PartialArcIsFlaggedButMeasured) {
  SyntheticStem stem;
  stem.visible_span_deg = 80;
  stem.noise_m = 0.003;
  const StemFit fit = FitOne(stem);
  EXPECT_FALSE(fit.ok);
  EXPECT_EQ(fit.quality, "partial_arc");
  EXPECT_LT(fit.arc_coverage_deg, 90);
  EXPECT_NEAR(fit.dbh_m, 0.30, 0.02);
}

// A 3 cm step in the radius at breast height (a wound, a fork, two stems):
// no straight taper fits three slices.
TEST(StemFitTest, InconsistentTaper) {
  std::mt19937_64 rng(3);
  PointCloud cloud;
  SyntheticStem low, high;
  low.length_m = 1.25;
  low.num_points = 1500;
  high.radius_at_bh_m = 0.12;
  high.num_points = 3000;
  AddStem(low, &rng, &cloud);
  AddStem(high, &rng, &cloud);
  // Drop the thin stem's points below 1.25 m: one stem with a step.
  std::vector<bool> keep(cloud.size(), true);
  for (size_t i = 1500; i < cloud.size(); ++i) keep[i] = cloud.Field("height_m")[i] >= 1.25;
  cloud.Filter(keep);
  const StemFit fit = FitStem(cloud, AllIndices(cloud), 1, config::FitDbhOptions(), 1);
  EXPECT_EQ(fit.quality, "inconsistent_taper") << fit.reason;
  EXPECT_LT(fit.slices_used, 3);
  EXPECT_THAT(fit.reason, HasSubstr("taper"));
}

// One slice swollen by 2 cm (a branch whorl) is dropped; the other four give the DBH.
TEST(StemFitTest, OutlierSliceIsRejected) {
  std::mt19937_64 rng(4);
  PointCloud cloud;
  SyntheticStem stem;
  AddStem(stem, &rng, &cloud);
  std::vector<bool> keep(cloud.size(), true);
  for (size_t i = 0; i < cloud.size(); ++i) keep[i] = std::abs(cloud.Field("height_m")[i] - 1.4) > 0.05;
  cloud.Filter(keep);
  SyntheticStem whorl = stem;
  whorl.radius_at_bh_m = 0.17;
  whorl.base_m.z() = 1.35;  // a band 1.35–1.45 m
  whorl.length_m = 0.1;
  whorl.num_points = 120;
  whorl.taper = 0;
  AddStem(whorl, &rng, &cloud);
  auto& h = cloud.AddField("height_m", FieldType::kFloat32);
  for (size_t i = cloud.size() - 120; i < cloud.size(); ++i) h[i] = cloud.xyz[i].z();
  const StemFit fit = FitStem(cloud, AllIndices(cloud), 1, config::FitDbhOptions(), 1);
  EXPECT_TRUE(fit.ok) << fit.reason;
  EXPECT_EQ(fit.slices_used, 4);
  EXPECT_NEAR(fit.dbh_m, 0.30, 0.003);
  EXPECT_THAT(fit.reason, HasSubstr("off the taper line"));
}

// A flat wall of trunk-labelled points (a fallen log's side, a rock) has no circle.
TEST(StemFitTest, NoCircleNoConvergence) {
  PointCloud cloud;
  auto& label = cloud.AddField("label", FieldType::kUInt8);
  auto& height = cloud.AddField("height_m", FieldType::kFloat32);
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(0, 1);
  for (int i = 0; i < 3000; ++i) {
    cloud.xyz.emplace_back(0.4 * u(rng), 0.0005 * u(rng), 3 * u(rng));
    label.push_back(2);
    height.push_back(cloud.xyz.back().z());
  }
  const StemFit fit = FitStem(cloud, AllIndices(cloud), 1, config::FitDbhOptions(), 1);
  EXPECT_EQ(fit.quality, "no_convergence") << fit.reason;
  EXPECT_FALSE(fit.ok);
}

// Foliage points inside the stem's slices are not trunk: they are ignored.
TEST(StemFitTest, OnlyTrunkPointsCount) {
  std::mt19937_64 rng(6);
  PointCloud cloud;
  SyntheticStem stem;
  AddStem(stem, &rng, &cloud);
  auto& label = cloud.AddField("label", FieldType::kUInt8);
  auto& height = cloud.AddField("height_m", FieldType::kFloat32);
  std::uniform_real_distribution<double> u(-0.5, 0.5);
  for (int i = 0; i < 2000; ++i) {
    cloud.xyz.emplace_back(u(rng), u(rng), 1.3 + u(rng));
    label.push_back(static_cast<double>(SemanticClass::kFoliage));
    height.push_back(cloud.xyz.back().z());
  }
  const StemFit fit = FitStem(cloud, AllIndices(cloud), 1, config::FitDbhOptions(), 1);
  EXPECT_TRUE(fit.ok) << fit.reason;
  EXPECT_NEAR(fit.dbh_m, 0.30, 0.002);
  EXPECT_GT(fit.num_inliers, 0.95 * fit.num_points);
}

TEST(StemFitTest, ErrorsNameTheProblem) {
  std::mt19937_64 rng(7);
  PointCloud cloud;
  AddStem(SyntheticStem(), &rng, &cloud);
  config::FitDbhOptions bad;
  bad.breast_height_m = 0;
  try {
    FitStem(cloud, AllIndices(cloud), 1, bad, 1);
    FAIL();
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("fit_dbh.breast_height_m: must be > 0"));
  }
  try {
    FitStem(cloud, {0, static_cast<uint32_t>(cloud.size())}, 3, config::FitDbhOptions(), 1);
    FAIL();
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("tree 3"));
  }
  cloud.RemoveField("height_m");
  try {
    FitStem(cloud, AllIndices(cloud), 1, config::FitDbhOptions(), 1);
    FAIL();
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("height_m"));
  }
}

// 40 stems in one map, fitted on 1 and 2 threads and one by one: identical.
TEST(StemFitTest, SameResultForAnyThreadCount) {
  std::mt19937_64 rng(8);
  PointCloud cloud;
  std::vector<StemPoints> stems;
  for (int i = 0; i < 40; ++i) {
    SyntheticStem stem;
    stem.base_m = {3.0 * (i % 8), 3.0 * (i / 8), 0};
    stem.lean_deg = i % 5;
    stem.lean_azimuth_deg = 40.0 * i;
    stem.visible_span_deg = 120 + 6 * i;
    stem.radius_at_bh_m = 0.06 + 0.004 * i;
    stem.noise_m = 0.01;
    stem.num_points = 2000;
    const size_t first = cloud.size();
    AddStem(stem, &rng, &cloud);
    StemPoints s;
    s.tree_id = 100 + i;
    for (size_t j = first; j < cloud.size(); ++j) s.point_indices.push_back(static_cast<uint32_t>(j));
    stems.push_back(s);
  }
  std::vector<StemFit> one, two;
  {
    tbb::global_control c(tbb::global_control::max_allowed_parallelism, 1);
    one = FitStems(cloud, stems, config::FitDbhOptions(), 5);
  }
  {
    tbb::global_control c(tbb::global_control::max_allowed_parallelism, 2);
    two = FitStems(cloud, stems, config::FitDbhOptions(), 5);
  }
  ASSERT_EQ(one.size(), stems.size());
  ASSERT_EQ(two.size(), stems.size());
  int ok = 0;
  for (size_t i = 0; i < stems.size(); ++i) {
    const StemFit single =
        FitStem(cloud, stems[i].point_indices, stems[i].tree_id, config::FitDbhOptions(), 5);
    for (const StemFit* f : {static_cast<const StemFit*>(&two[i]), &single}) {
      EXPECT_EQ(one[i].tree_id, f->tree_id);
      EXPECT_EQ(one[i].quality, f->quality);
      EXPECT_EQ(one[i].reason, f->reason);
      EXPECT_EQ(std::isnan(one[i].dbh_m), std::isnan(f->dbh_m));
      if (!std::isnan(one[i].dbh_m)) {
        EXPECT_EQ(one[i].dbh_m, f->dbh_m) << i;
      }
      EXPECT_EQ(one[i].num_inliers, f->num_inliers);
    }
    ok += one[i].ok ? 1 : 0;
  }
  EXPECT_GT(ok, 30);
}

}  // namespace
}  // namespace forestinv::trees
