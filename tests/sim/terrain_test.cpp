#include "forestinv/sim/terrain.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>

#include "forestinv/core/error.hpp"

namespace forestinv::sim {
namespace {

constexpr double kPi = 3.14159265358979323846;

config::SceneOptions Flat() {
  config::SceneOptions o;
  o.slope_deg = 0;
  o.undulation_amplitude_m = 0;
  o.micro_relief_m = 0;
  return o;
}

TEST(TerrainTest, PlainSlopeHasTheConfiguredGradientAndDescendsTowardsTheAzimuth) {
  config::SceneOptions o = Flat();
  o.slope_deg = 20;
  o.slope_azimuth_deg = 30;
  const Terrain t(o, 1);
  const double az = 30 * kPi / 180;
  const double h = 0.5;
  // Finite differences along the fall line and across it.
  const double along = (t.HeightAt(h * std::cos(az), h * std::sin(az)) - t.HeightAt(0, 0)) / h;
  const double across = (t.HeightAt(-h * std::sin(az), h * std::cos(az)) - t.HeightAt(0, 0)) / h;
  EXPECT_NEAR(along, -std::tan(20 * kPi / 180), 1e-9);
  EXPECT_NEAR(across, 0.0, 1e-9);
}

TEST(TerrainTest, FullTerrainKeepsTheMeanSlope) {
  config::SceneOptions o;  // default undulation and micro-relief on top
  o.slope_deg = 20;
  o.slope_azimuth_deg = 200;
  const Terrain t(o, 7);
  // Least-squares plane over the meshed area: the undulation averages out.
  Eigen::MatrixXd a(0, 3);
  std::vector<double> z;
  std::vector<Eigen::Vector3d> rows;
  for (double x = -t.HalfExtentX(); x <= t.HalfExtentX(); x += 0.5) {
    for (double y = -t.HalfExtentY(); y <= t.HalfExtentY(); y += 0.5) {
      rows.emplace_back(x, y, 1);
      z.push_back(t.HeightAt(x, y));
    }
  }
  a.resize(static_cast<Eigen::Index>(rows.size()), 3);
  Eigen::VectorXd b(static_cast<Eigen::Index>(rows.size()));
  for (size_t i = 0; i < rows.size(); ++i) {
    a.row(static_cast<Eigen::Index>(i)) = rows[i].transpose();
    b[static_cast<Eigen::Index>(i)] = z[i];
  }
  const Eigen::Vector3d plane = a.colPivHouseholderQr().solve(b);
  const double slope_deg = std::atan(std::hypot(plane.x(), plane.y())) * 180 / kPi;
  // The plane descends towards 200°: its gradient points to 20°.
  const double uphill_deg = std::atan2(plane.y(), plane.x()) * 180 / kPi;
  EXPECT_NEAR(slope_deg, 20.0, 1.0);
  EXPECT_NEAR(uphill_deg, 20.0, 3.0);
}

TEST(TerrainTest, NormalIsTheDerivativeOfTheHeight) {
  config::SceneOptions o;
  o.slope_deg = 12;
  o.micro_relief_m = 0.05;
  const Terrain t(o, 3);
  const double e = 1e-5;
  for (double x : {-13.1, -2.27, 0.0, 3.9, 17.33}) {
    for (double y : {-8.8, 0.41, 6.05}) {
      const double gx = (t.HeightAt(x + e, y) - t.HeightAt(x - e, y)) / (2 * e);
      const double gy = (t.HeightAt(x, y + e) - t.HeightAt(x, y - e)) / (2 * e);
      const Eigen::Vector3d expected = Eigen::Vector3d(-gx, -gy, 1).normalized();
      EXPECT_NEAR((t.NormalAt(x, y) - expected).norm(), 0.0, 1e-6) << x << ", " << y;
    }
  }
}

TEST(TerrainTest, HeightIsSmoothAcrossNoiseCells) {
  config::SceneOptions o = Flat();
  o.micro_relief_m = 0.1;
  const Terrain t(o, 11);
  // Walk finely across many lattice cells: steps stay proportional to the
  // step length (no jumps) and slopes stay bounded.
  const double step = 1e-3;
  double worst = 0;
  for (double x = -5; x < 5; x += step) {
    worst = std::max(worst, std::abs(t.HeightAt(x + step, 0.3) - t.HeightAt(x, 0.3)) / step);
  }
  EXPECT_GT(worst, 0.01);  // there is relief
  EXPECT_LT(worst, 1.5);   // but no cliff: 0.1 m relief at ~0.4–0.8 m scale
}

TEST(TerrainTest, ReliefAmplitudesFollowTheOptions) {
  config::SceneOptions o = Flat();
  o.micro_relief_m = 0.03;
  const Terrain micro(o, 5);
  o.micro_relief_m = 0;
  o.undulation_amplitude_m = 0.3;
  const Terrain waves(o, 5);
  double micro_max = 0, micro_sq = 0, wave_sq = 0;
  int n = 0;
  for (double x = -30; x <= 30; x += 0.21) {
    for (double y = -30; y <= 30; y += 0.23) {
      const double hm = micro.HeightAt(x, y), hw = waves.HeightAt(x, y);
      micro_max = std::max(micro_max, std::abs(hm));
      micro_sq += hm * hm;
      wave_sq += hw * hw;
      ++n;
    }
  }
  EXPECT_GT(micro_max, 0.015);
  EXPECT_LE(micro_max, 0.03 * 1.05);
  EXPECT_GT(std::sqrt(micro_sq / n), 0.003);
  // The waves sum to the variance of one sinusoid of amplitude 0.3 (RMS 0.21).
  EXPECT_NEAR(std::sqrt(wave_sq / n), 0.3 / std::sqrt(2.0), 0.07);
}

TEST(TerrainTest, DeterministicInOptionsAndSeed) {
  const config::SceneOptions o;
  const Terrain a(o, 42), b(o, 42), c(o, 43);
  bool differs = false;
  for (double x = -10; x <= 10; x += 1.7) {
    EXPECT_EQ(a.HeightAt(x, 0.5 * x), b.HeightAt(x, 0.5 * x));
    differs = differs || a.HeightAt(x, 0.5 * x) != c.HeightAt(x, 0.5 * x);
  }
  EXPECT_TRUE(differs);
}

TEST(TerrainTest, MeshIsAGroundGridOnTheHeightField) {
  config::SceneOptions o;
  o.slope_deg = 15;
  o.plot_size_x_m = 10;
  o.plot_size_y_m = 6;
  o.margin_m = 2;
  o.terrain_cell_m = 0.5;
  const Terrain t(o, 9);
  SceneGeometry g;
  t.AppendMesh(&g);
  // 14 m × 10 m at 0.5 m: 28 × 20 cells, two triangles each.
  EXPECT_EQ(g.triangles.size(), 2u * 28 * 20);
  EXPECT_EQ(g.vertices.size(), 29u * 21);
  Eigen::Vector3f lo = g.vertices[0], hi = g.vertices[0];
  for (const Eigen::Vector3f& v : g.vertices) {
    EXPECT_NEAR(v.z(), t.HeightAt(v.x(), v.y()), 2e-6);
    lo = lo.cwiseMin(v);
    hi = hi.cwiseMax(v);
  }
  EXPECT_FLOAT_EQ(lo.x(), -7);
  EXPECT_FLOAT_EQ(hi.x(), 7);
  EXPECT_FLOAT_EQ(lo.y(), -5);
  EXPECT_FLOAT_EQ(hi.y(), 5);
  ASSERT_EQ(g.triangle_tags.size(), g.triangles.size());
  for (size_t i = 0; i < g.triangles.size(); ++i) {
    const SurfaceTag& tag = g.tags[g.triangle_tags[i]];
    EXPECT_EQ(tag.semantic_class, SemanticClass::kGround);
    EXPECT_EQ(tag.tree_id, -1);
    EXPECT_NEAR(tag.reflectivity, 0.2f, 0.05f);
    const Eigen::Vector3f a = g.vertices[g.triangles[i][0]], b = g.vertices[g.triangles[i][1]],
                          c = g.vertices[g.triangles[i][2]];
    EXPECT_GT((b - a).cross(c - a).z(), 0) << "triangle " << i << " faces down";
  }
}

TEST(TerrainTest, RejectsBadOptionsNamingTheKey) {
  config::SceneOptions o;
  o.slope_deg = 35;
  try {
    Terrain t(o, 1);
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), ::testing::HasSubstr("slope_deg"));
  }
}

}  // namespace
}  // namespace forestinv::sim
