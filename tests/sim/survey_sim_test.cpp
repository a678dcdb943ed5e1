#include "forestinv/sim/survey_sim.hpp"

#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <Eigen/Dense>
#include <cmath>
#include <cstring>

#include "forestinv/core/error.hpp"
#include "sim/ray_test_scenes.hpp"

namespace forestinv::sim {
namespace {

using testing::AddGroundGrid;
using testing::AddVerticalCylinder;
using testing::FacetInradius;
using testing::OrbitMotion;
using testing::UniformMotion;

constexpr float kStemRadiusM = 0.15f;
constexpr int kStemSegments = 96;
const Eigen::Vector2f kStemXy(5.0f, 0.0f);
constexpr int32_t kTreeId = 7;

// Ground at z = 0 (40 m × 40 m) with one vertical stem 5 m east of the origin.
SceneGeometry StemScene() {
  SceneGeometry g;
  AddGroundGrid(&g, 0.0f, 20, 80, g.AddTag(SurfaceTag{SemanticClass::kGround, -1, 0.2f}));
  AddVerticalCylinder(&g, kStemXy, kStemRadiusM, 0.0f, 6.0f, kStemSegments, 12,
                      g.AddTag(SurfaceTag{SemanticClass::kTrunk, kTreeId, 0.5f}));
  return g;
}

config::SensorOptions Sensor(const std::string& model) {
  config::SensorOptions s;
  s.model = model;
  s.range_noise_m = 0.01;
  s.dropout_probability = 0.0;
  s.beam_divergence_mrad = 0.0;  // no footprint: every point is an ordinary return
  return s;
}

Eigen::Isometry3d ImuFromLidar(const config::SensorOptions& s) {
  const auto& e = s.imu_from_lidar_xyz_qxyzw;
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() = Eigen::Quaterniond(e[6], e[3], e[4], e[5]).normalized().toRotationMatrix();
  t.translation() = Eigen::Vector3d(e[0], e[1], e[2]);
  return t;
}

// A point back in the world with the LiDAR pose at `t_s`.
Eigen::Vector3d ToWorld(const Trajectory& trajectory, const config::SensorOptions& sensor,
                        double t_s, const SimPoint& p) {
  return trajectory.StateAt(t_s).world_from_body * ImuFromLidar(sensor) *
         p.xyz_lidar_m.cast<double>();
}

double PointTime(const SimFrame& frame, const SimPoint& p) {
  return frame.start_time_s + static_cast<double>(p.time_offset_ns) * 1e-9;
}

double StemResidual(const Eigen::Vector3d& w) {
  return (w.head<2>() - kStemXy.cast<double>()).norm() - kStemRadiusM;
}

std::vector<SimFrame> RunSurvey(const RayCaster& caster, const SceneGeometry& scene,
                                const Trajectory& trajectory, const config::SensorOptions& sensor,
                                uint64_t seed, std::vector<TreeTruth>* trees = nullptr,
                                SurveyStats* stats = nullptr) {
  const auto model = MakeLidarModel(sensor);
  std::vector<SimFrame> frames;
  const SurveyStats s = SimulateScans(caster, scene, trajectory, *model, sensor, seed, trees,
                                      [&](const SimFrame& f) { frames.push_back(f); });
  if (stats != nullptr) *stats = s;
  return frames;
}

// Kåsa's algebraic circle fit: linear least squares on x² + y² + D x + E y + F = 0.
Eigen::Vector3d FitCircle(const std::vector<Eigen::Vector2d>& xy) {
  Eigen::MatrixXd a(xy.size(), 3);
  Eigen::VectorXd b(xy.size());
  for (size_t i = 0; i < xy.size(); ++i) {
    a.row(i) << xy[i].x(), xy[i].y(), 1;
    b(i) = -xy[i].squaredNorm();
  }
  const Eigen::Vector3d def = a.colPivHouseholderQr().solve(b);
  const Eigen::Vector2d c = -0.5 * def.head<2>();
  return {c.x(), c.y(), std::sqrt(c.squaredNorm() - def(2))};
}

TEST(SurveySimTest, StemPointsLieOnTheCylinderWithinTheRangeNoise) {
  const SceneGeometry scene = StemScene();
  const RayCaster caster(scene);
  const UniformMotion still(0.3, {0, 0, 1.0}, Eigen::Vector3d::Zero(), 0.0);
  const config::SensorOptions sensor = Sensor("vlp16");
  const std::vector<SimFrame> frames = RunSurvey(caster, scene, still, sensor, 1);
  ASSERT_EQ(frames.size(), 3u);
  std::vector<Eigen::Vector2d> xy;
  int within_3_sigma = 0;
  double max_abs = 0;
  for (const SimFrame& f : frames) {
    for (const SimPoint& p : f.points) {
      if (p.semantic_class != SemanticClass::kTrunk) continue;
      EXPECT_EQ(p.tree_id, kTreeId);
      EXPECT_EQ(p.tag, kTagNormal);
      const Eigen::Vector3d w = ToWorld(still, sensor, PointTime(f, p), p);
      // Facets sit between the inradius and the radius; allow for that too.
      const double facet = kStemRadiusM - FacetInradius(kStemRadiusM, kStemSegments);
      const double r = StemResidual(w);
      const double excess = r > 0 ? r : std::min(0.0, r + facet);
      within_3_sigma += std::abs(excess) <= 3 * sensor.range_noise_m ? 1 : 0;
      max_abs = std::max(max_abs, std::abs(excess));
      xy.push_back(w.head<2>());
    }
  }
  ASSERT_GT(xy.size(), 300u);
  EXPECT_GE(within_3_sigma, 0.99 * xy.size());
  EXPECT_LT(max_abs, 5 * sensor.range_noise_m);
  const Eigen::Vector3d circle = FitCircle(xy);
  EXPECT_NEAR(circle.x(), kStemXy.x(), 0.01);
  EXPECT_NEAR(circle.y(), kStemXy.y(), 0.01);
  EXPECT_NEAR(circle.z(), kStemRadiusM, 0.01);
}

TEST(SurveySimTest, GroundPointsLieOnThePlane) {
  const SceneGeometry scene = StemScene();
  const RayCaster caster(scene);
  const UniformMotion still(0.2, {0, 0, 1.0}, Eigen::Vector3d::Zero(), 0.0);
  for (const std::string model : {"mid360", "vlp16", "os1-64"}) {
    const config::SensorOptions sensor = Sensor(model);
    const std::vector<SimFrame> frames = RunSurvey(caster, scene, still, sensor, 2);
    ASSERT_EQ(frames.size(), 2u) << model;
    for (const SimFrame& f : frames) {
      int ground = 0, outliers = 0;
      double sum_z = 0;
      for (const SimPoint& p : f.points) {
        ASSERT_GE(p.intensity, 0.0f);
        ASSERT_LE(p.intensity, 255.0f);
        if (p.semantic_class != SemanticClass::kGround) continue;
        ++ground;
        const double z = ToWorld(still, sensor, PointTime(f, p), p).z();
        sum_z += z;
        outliers += std::abs(z) > 3 * sensor.range_noise_m ? 1 : 0;
        EXPECT_LT(std::abs(z), 5 * sensor.range_noise_m) << model;
      }
      EXPECT_GT(ground, 1000) << model;
      EXPECT_LT(outliers, 0.01 * ground) << model;
      EXPECT_NEAR(sum_z / ground, 0.0, 0.002) << model << ": noise is unbiased";
      EXPECT_DOUBLE_EQ(f.start_time_s, 0.1 * f.frame_index);
    }
  }
}

// The sensor inside a 20 m hollow sphere: every beam meets a surface.
SceneGeometry Enclosure() {
  SceneGeometry g;
  g.AddSphere({0, 0, 0}, 20.0f, g.AddTag(SurfaceTag{SemanticClass::kOther, -1, 0.5f}));
  return g;
}

TEST(SurveySimTest, PointTimesSpanTheFrame) {
  const SceneGeometry scene = Enclosure();
  const RayCaster caster(scene);
  const UniformMotion still(0.3, {0, 0, 0}, Eigen::Vector3d::Zero(), 0.0);
  for (const std::string model : {"mid360", "vlp16", "os1-64"}) {
    const std::vector<SimFrame> frames = RunSurvey(caster, scene, still, Sensor(model), 2);
    ASSERT_EQ(frames.size(), 3u) << model;
    for (const SimFrame& f : frames) {
      ASSERT_FALSE(f.points.empty());
      int64_t min_ns = INT64_MAX, max_ns = INT64_MIN;
      for (size_t i = 0; i < f.points.size(); ++i) {
        const int64_t t = f.points[i].time_offset_ns;
        min_ns = std::min(min_ns, t);
        max_ns = std::max(max_ns, t);
        if (i > 0) {
          ASSERT_GE(t, f.points[i - 1].time_offset_ns) << model << ": firing order";
        }
      }
      EXPECT_GE(min_ns, 0);
      EXPECT_LT(min_ns, 100'000) << model << ": points from the frame start";
      EXPECT_GT(max_ns, 99'800'000) << model << ": to its end";
      EXPECT_LT(max_ns, 100'000'000) << model;
    }
  }
}

TEST(SurveySimTest, MotionDistortionFollowsThePoseAtEachPointsTime) {
  const SceneGeometry scene = StemScene();
  const RayCaster caster(scene);
  // 2 m/s forward, climbing 0.3 m/s and turning at 1 rad/s: ~0.2 m and ~6°
  // of motion within one frame.
  const UniformMotion moving(0.3, {-1, -0.5, 1.0}, {2, 0.5, 0.3}, 1.0);
  config::SensorOptions sensor = Sensor("mid360");
  // A lever arm and a rotated mounting, so the extrinsic has to be applied.
  sensor.imu_from_lidar_xyz_qxyzw = {0.2, -0.1, 0.3, 0, 0, std::sqrt(0.5), std::sqrt(0.5)};
  const std::vector<SimFrame> frames = RunSurvey(caster, scene, moving, sensor, 3);
  ASSERT_EQ(frames.size(), 3u);
  // Distance to the true surface: height for ground, radial offset for the stem.
  const auto surface_error = [](const SimPoint& p, const Eigen::Vector3d& w) {
    return p.semantic_class == SemanticClass::kGround ? w.z() : StemResidual(w);
  };
  double sq_true = 0, sq_frame_start = 0;
  int ground = 0, stem = 0;
  for (const SimFrame& f : frames) {
    for (const SimPoint& p : f.points) {
      const double e = surface_error(p, ToWorld(moving, sensor, PointTime(f, p), p));
      const double e_start = surface_error(p, ToWorld(moving, sensor, f.start_time_s, p));
      EXPECT_LT(std::abs(e), 5 * sensor.range_noise_m);
      sq_true += e * e;
      sq_frame_start += e_start * e_start;
      (p.semantic_class == SemanticClass::kGround ? ground : stem) += 1;
    }
  }
  ASSERT_GT(ground, 1000);
  ASSERT_GT(stem, 200);
  const double n = ground + stem;
  const double rms_true = std::sqrt(sq_true / n), rms_start = std::sqrt(sq_frame_start / n);
  EXPECT_LT(rms_true, 1.5 * sensor.range_noise_m);
  EXPECT_GT(rms_start, 5 * rms_true) << "points are distorted: one pose per frame does not fit";
}

TEST(SurveySimTest, SameSeedSameBytesForAnyThreadCount) {
  const SceneGeometry scene = StemScene();
  const RayCaster caster(scene);
  const UniformMotion moving(0.2, {0, 0, 1.0}, {1, 0, 0}, 0.3);
  config::SensorOptions sensor = Sensor("vlp16");
  sensor.dropout_probability = 0.05;
  sensor.beam_divergence_mrad = 3.0;
  std::vector<SimFrame> one, two, other_seed;
  {
    tbb::global_control limit(tbb::global_control::max_allowed_parallelism, 1);
    one = RunSurvey(caster, scene, moving, sensor, 42);
  }
  {
    tbb::global_control limit(tbb::global_control::max_allowed_parallelism, 2);
    two = RunSurvey(caster, scene, moving, sensor, 42);
  }
  other_seed = RunSurvey(caster, scene, moving, sensor, 43);
  ASSERT_EQ(one.size(), two.size());
  for (size_t k = 0; k < one.size(); ++k) {
    ASSERT_EQ(one[k].points.size(), two[k].points.size());
    EXPECT_EQ(0, std::memcmp(one[k].points.data(), two[k].points.data(),
                             one[k].points.size() * sizeof(SimPoint)))
        << "frame " << k;
  }
  ASSERT_FALSE(other_seed[0].points.empty());
  const bool same = other_seed[0].points.size() == one[0].points.size() &&
                    std::memcmp(other_seed[0].points.data(), one[0].points.data(),
                                one[0].points.size() * sizeof(SimPoint)) == 0;
  EXPECT_FALSE(same) << "another seed, other noise";
}

TEST(SurveySimTest, DropoutRateAndRangeLimits) {
  const SceneGeometry scene = Enclosure();
  const RayCaster caster(scene);
  const UniformMotion still(0.5, {0, 0, 0}, Eigen::Vector3d::Zero(), 0.0);
  config::SensorOptions sensor = Sensor("vlp16");
  sensor.dropout_probability = 0.2;
  SurveyStats stats;
  std::vector<SimFrame> frames = RunSurvey(caster, scene, still, sensor, 5, nullptr, &stats);
  ASSERT_EQ(stats.num_frames, 5);
  EXPECT_EQ(stats.num_points, stats.num_beams - stats.num_dropouts) << "only dropouts are lost";
  const double n = static_cast<double>(stats.num_beams);
  const double rate = stats.num_dropouts / n;
  const double sigma = std::sqrt(0.2 * 0.8 / n);
  EXPECT_NEAR(rate, 0.2, 4 * sigma);
  for (const SimPoint& p : frames[0].points) {
    // The LiDAR sits 0.1 m above the sphere's centre (the default lever arm).
    const Eigen::Vector3d d = p.xyz_lidar_m.cast<double>().normalized();
    const double b = 0.1 * d.z();
    const double expected = -b + std::sqrt(b * b - (0.01 - 400));
    ASSERT_NEAR(p.xyz_lidar_m.norm(), expected, 6 * sensor.range_noise_m);
  }

  sensor.dropout_probability = 0;
  sensor.max_range_m = 15;
  RunSurvey(caster, scene, still, sensor, 5, nullptr, &stats);
  EXPECT_EQ(stats.num_points, 0) << "beyond max_range_m";
  sensor.max_range_m = 70;
  sensor.min_range_m = 25;
  RunSurvey(caster, scene, still, sensor, 5, nullptr, &stats);
  EXPECT_EQ(stats.num_points, 0) << "closer than min_range_m";
}

// A stem 5 m away in front of a wall at x = 15 m, nothing else: beams
// grazing the stem's silhouette straddle it and the wall.
TEST(SurveySimTest, MixedEdgeEchoesFallBetweenStemAndBackground) {
  SceneGeometry scene;
  AddVerticalCylinder(&scene, kStemXy, kStemRadiusM, -5.0f, 6.0f, kStemSegments, 12,
                      scene.AddTag(SurfaceTag{SemanticClass::kTrunk, kTreeId, 0.5f}));
  const uint32_t wall = scene.AddTag(SurfaceTag{SemanticClass::kOther, -1, 0.6f});
  scene.AddTriangle({15, -20, -10}, {15, 20, -10}, {15, 20, 10}, wall);
  scene.AddTriangle({15, -20, -10}, {15, 20, 10}, {15, -20, 10}, wall);
  const RayCaster caster(scene);
  const UniformMotion still(1.0, {0, 0, 1.0}, Eigen::Vector3d::Zero(), 0.0);
  config::SensorOptions sensor = Sensor("vlp16");
  sensor.beam_divergence_mrad = 3.0;
  SurveyStats stats;
  const std::vector<SimFrame> frames = RunSurvey(caster, scene, still, sensor, 9, nullptr, &stats);
  int ghosts = 0, trunk_ghosts = 0, wall_ghosts = 0;
  const double front_x = kStemXy.x() - kStemRadiusM;
  for (const SimFrame& f : frames) {
    for (const SimPoint& p : f.points) {
      const Eigen::Vector3d w = ToWorld(still, sensor, PointTime(f, p), p);
      if (p.tag != kTagMixedEdge) {
        // Ordinary returns stay on a surface.
        const bool on_surface = std::abs(w.x() - 15) < 0.05 || std::abs(StemResidual(w)) < 0.05;
        EXPECT_TRUE(on_surface) << w.transpose();
        continue;
      }
      ++ghosts;
      // On a beam grazing the silhouette (|y| ≈ r·x / 5 m), between the stem
      // and the wall.
      EXPECT_GT(w.x(), front_x - 0.05);
      EXPECT_LT(w.x(), 15.05);
      EXPECT_LT(std::abs(w.y()), kStemRadiusM * w.x() / front_x + 0.05) << w.transpose();
      EXPECT_GT(std::abs(StemResidual(w)), 0.0) << "not inside the stem";
      // Labelled with the surface holding most of the footprint: the ghost
      // sits nearer to that surface.
      const double mid_x = 0.5 * (front_x + 15);
      if (p.semantic_class == SemanticClass::kTrunk) {
        ++trunk_ghosts;
        EXPECT_EQ(p.tree_id, kTreeId);
        EXPECT_LT(w.x(), mid_x);
      } else {
        EXPECT_EQ(p.semantic_class, SemanticClass::kOther);
        ++wall_ghosts;
        EXPECT_GT(w.x(), mid_x);
      }
    }
  }
  EXPECT_EQ(stats.num_mixed_points, ghosts);
  EXPECT_GT(trunk_ghosts, 10);
  EXPECT_GT(wall_ghosts, 10);

  sensor.beam_divergence_mrad = 0;
  RunSurvey(caster, scene, still, sensor, 9, nullptr, &stats);
  EXPECT_EQ(stats.num_mixed_points, 0) << "a zero footprint never straddles an edge";
}

TEST(SurveySimTest, IntensityFollowsReflectivityIncidenceAndRange) {
  SceneGeometry scene;
  const uint32_t tag = scene.AddTag(SurfaceTag{SemanticClass::kOther, -1, 0.5f});
  scene.AddTriangle({6, -30, -30}, {6, 30, -30}, {6, 0, 30}, tag);  // a wall facing the sensor
  const RayCaster caster(scene);
  const UniformMotion still(0.1, {0, 0, -0.1}, Eigen::Vector3d::Zero(), 0.0);
  const config::SensorOptions sensor = Sensor("os1-64");
  const std::vector<SimFrame> frames = RunSurvey(caster, scene, still, sensor, 4);
  ASSERT_EQ(frames.size(), 1u);
  double sum = 0;
  int n = 0;
  for (const SimPoint& p : frames[0].points) {
    const Eigen::Vector3f d = p.xyz_lidar_m.normalized();
    if (d.x() < 0.99f) continue;  // near-normal incidence only
    sum += p.intensity - EchoIntensity(0.5f, d.x(), p.xyz_lidar_m.norm());
    ++n;
  }
  ASSERT_GT(n, 100);
  EXPECT_NEAR(sum / n, 0.0, 1.0) << "noise averages out";
  EXPECT_GT(EchoIntensity(0.5f, 1, 6), EchoIntensity(0.2f, 1, 6));
  EXPECT_GT(EchoIntensity(0.5f, 1, 6), EchoIntensity(0.5f, 0.5f, 6));
  EXPECT_GT(EchoIntensity(0.5f, 1, 6), EchoIntensity(0.5f, 1, 40));
  EXPECT_LE(EchoIntensity(1, 1, 0.1f), 150.0f) << "diffuse targets stay in Livox's 0-150";
}

TEST(SurveySimTest, VisibleFractionCountsSeenSectorsAtBreastHeight) {
  const SceneGeometry scene = StemScene();
  const RayCaster caster(scene);
  std::vector<TreeTruth> trees(2);
  trees[0].tree_id = kTreeId;
  trees[0].breast_height_centre_m = Eigen::Vector3d(kStemXy.x(), kStemXy.y(), 1.3);
  trees[1].tree_id = 99;  // not in the scene
  trees[1].visible_fraction = 0.5;
  // Static, 5 m west of the stem: close to half the circumference.
  const UniformMotion still(0.3, {0, 0, 1.2}, Eigen::Vector3d::Zero(), 0.0);
  config::SensorOptions sensor = Sensor("vlp16");
  RunSurvey(caster, scene, still, sensor, 6, &trees);
  EXPECT_GT(trees[0].visible_fraction, 0.35);
  // 176.6° are in view (acos(r / d) either side): at most 19 sectors.
  EXPECT_LE(trees[0].visible_fraction, 19.0 / 36);
  EXPECT_EQ(trees[1].visible_fraction, 0.0);
  // A full orbit round the stem sees all of it.
  const OrbitMotion orbit(6.0, {kStemXy.x(), kStemXy.y(), 1.2}, 4.0, 2 * testing::kPi / 6.0);
  RunSurvey(caster, scene, orbit, sensor, 6, &trees);
  EXPECT_GT(trees[0].visible_fraction, 0.9);
}

// Wind moves foliage returns and nothing else: with the same beams, stem and
// ground points are the same bytes, foliage points are displaced by at most
// 1.1 × sway_m along each horizontal axis (sway and flutter at their peaks
// together), by different amounts at different times.
TEST(SurveySimTest, WindMovesOnlyTheFoliage) {
  SceneGeometry scene = StemScene();
  AddVerticalCylinder(&scene, Eigen::Vector2f(-4.0f, 0.0f), 1.0f, 1.0f, 5.0f, 48, 8,
                      scene.AddTag(SurfaceTag{SemanticClass::kFoliage, 9, 0.4f}));
  const RayCaster caster(scene);
  const UniformMotion still(0.5, {0, 0, 1.0}, Eigen::Vector3d::Zero(), 0.0);
  const config::SensorOptions sensor = Sensor("vlp16");
  const auto model = MakeLidarModel(sensor);
  const Wind wind{0.3, 2.0};
  size_t foliage = 0, moved_far = 0;
  double largest = 0;
  for (int64_t frame = 0; frame < 3; ++frame) {
    const SimFrame calm = SimulateFrame(caster, scene, still, *model, sensor, 1, frame);
    const SimFrame windy = SimulateFrame(caster, scene, still, *model, sensor, 1, frame, wind);
    ASSERT_EQ(calm.points.size(), windy.points.size());
    for (size_t i = 0; i < calm.points.size(); ++i) {
      const SimPoint &a = calm.points[i], &b = windy.points[i];
      ASSERT_EQ(a.semantic_class, b.semantic_class);
      const double moved = (a.xyz_lidar_m - b.xyz_lidar_m).norm();
      if (a.semantic_class != SemanticClass::kFoliage) {
        EXPECT_EQ(moved, 0.0) << i;
        continue;
      }
      ++foliage;
      largest = std::max(largest, moved);
      moved_far += moved > 0.1 ? 1 : 0;
    }
  }
  ASSERT_GT(foliage, 100u);
  EXPECT_LE(largest, std::sqrt(2.0 * 1.1 * 1.1 + 0.35 * 0.35 * 0.25) * wind.sway_m + 1e-6);
  EXPECT_GT(moved_far, foliage / 4);
  // The same place sways differently over time, and differently on another tree.
  const Eigen::Vector3f p(-4.0f, 1.0f, 3.0f);
  EXPECT_GT((WindOffset(wind, p, 9, 0.0) - WindOffset(wind, p, 9, 0.5)).norm(), 0.01f);
  EXPECT_GT((WindOffset(wind, p, 9, 0.0) - WindOffset(wind, p, 10, 0.0)).norm(), 0.01f);
  EXPECT_EQ(WindOffset(Wind{0.0, 2.0}, p, 9, 1.0), Eigen::Vector3f::Zero());
}

TEST(SurveySimTest, BadSensorOptionsNameTheKey) {
  const SceneGeometry scene = StemScene();
  const RayCaster caster(scene);
  const UniformMotion still(0.3, {0, 0, 1.0}, Eigen::Vector3d::Zero(), 0.0);
  config::SensorOptions sensor = Sensor("vlp16");
  const auto model = MakeLidarModel(sensor);
  sensor.range_noise_m = -1;
  try {
    SimulateFrame(caster, scene, still, *model, sensor, 1, 0);
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(std::string(e.what()).rfind("sensor.range_noise_m:", 0), 0u) << e.what();
  }
}

}  // namespace
}  // namespace forestinv::sim
