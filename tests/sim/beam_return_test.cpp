#include "forestinv/sim/beam_return.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "sim/ray_test_scenes.hpp"

namespace forestinv::sim {
namespace {

using testing::AddGroundGrid;

BeamPhysics Physics(float divergence_mrad) {
  BeamPhysics p;
  p.range_noise_m = 0.0f;
  p.dropout_probability = 0.0f;
  p.beam_divergence_rad = divergence_mrad * 1e-3f;
  return p;
}

TEST(BeamReturnTest, FlatSurfaceGivesAnOrdinaryReturnAtTheCentreRange) {
  SceneGeometry g;
  g.AddTriangle({4, -10, -10}, {4, 10, -10}, {4, 0, 10},
                g.AddTag(SurfaceTag{SemanticClass::kOther, 3, 0.5f}));
  const RayCaster caster(g);
  const Eigen::Vector3f d = Eigen::Vector3f(1, 0.2f, 0.1f).normalized();
  const BeamReturn r =
      TraceBeam(caster, g, Eigen::Vector3f::Zero(), d, Physics(3), BeamRandom(1, 0, 0));
  ASSERT_TRUE(r.valid);
  EXPECT_EQ(r.tag, kTagNormal);
  EXPECT_NEAR(r.range_m, 4 / d.x(), 1e-4);
  EXPECT_EQ(r.surface, 0u);
  EXPECT_NEAR(r.intensity, EchoIntensity(0.5f, d.x(), 4 / d.x()), 4 * 3.0f)
      << "within intensity noise";
}

TEST(BeamReturnTest, GrazingGroundIsNotTakenForAnEdge) {
  SceneGeometry g;
  AddGroundGrid(&g, 0.0f, 60, 240, g.AddTag(SurfaceTag{SemanticClass::kGround, -1, 0.2f}));
  const RayCaster caster(g);
  const Eigen::Vector3f origin(0, 0, 1.2f);
  int valid = 0;
  for (int i = 0; i < 2000; ++i) {
    // Elevations from −1° (hits at ~70 m) to −20°, all azimuths.
    const double el = -(1.0 + 19.0 * (i % 100) / 100.0) * testing::kPi / 180;
    const double az = 2 * testing::kPi * (i / 100) / 20.0;
    const Eigen::Vector3f d(static_cast<float>(std::cos(el) * std::cos(az)),
                            static_cast<float>(std::cos(el) * std::sin(az)),
                            static_cast<float>(std::sin(el)));
    const BeamReturn r = TraceBeam(caster, g, origin, d, Physics(3), BeamRandom(2, 0, i));
    if (!r.valid) continue;
    ++valid;
    EXPECT_EQ(r.tag, kTagNormal) << "elevation " << el;
    EXPECT_NEAR((origin + r.range_m * d).z(), 0.0f, 0.02f) << "elevation " << el;
  }
  EXPECT_GT(valid, 1500);
}

TEST(BeamReturnTest, DropoutsAndZeroDivergence) {
  SceneGeometry g;
  g.AddSphere({0, 0, 0}, 10, g.AddTag(SurfaceTag{}));
  const RayCaster caster(g);
  BeamPhysics all_lost = Physics(2);
  all_lost.dropout_probability = 0.999999f;
  const BeamReturn lost = TraceBeam(caster, g, Eigen::Vector3f::Zero(), Eigen::Vector3f::UnitX(),
                                    all_lost, BeamRandom(3, 0, 0));
  EXPECT_FALSE(lost.valid);
  EXPECT_TRUE(lost.dropped);
  const BeamReturn kept = TraceBeam(caster, g, Eigen::Vector3f::Zero(), Eigen::Vector3f::UnitX(),
                                    Physics(0), BeamRandom(3, 0, 0));
  EXPECT_TRUE(kept.valid);
  EXPECT_FALSE(kept.dropped);
  EXPECT_NEAR(kept.range_m, 10, 1e-4);
}

// Beams swept across the edge of a near panel (x = 5, y < 0) in front of a
// wall (x = 10): those straddling the edge either merge into a ghost or give
// the echo of the part holding most of the energy.
TEST(BeamReturnTest, EdgeBeamsMergeOrReportTheStrongerPart) {
  SceneGeometry g;
  const uint32_t panel = g.AddTag(SurfaceTag{SemanticClass::kTrunk, 1, 0.5f});
  const uint32_t wall = g.AddTag(SurfaceTag{SemanticClass::kOther, -1, 0.5f});
  g.AddTriangle({5, -10, -10}, {5, 0, -10}, {5, 0, 10}, panel);
  g.AddTriangle({5, -10, -10}, {5, 0, 10}, {5, -10, 10}, panel);
  g.AddTriangle({10, -20, -10}, {10, 20, -10}, {10, 0, 10}, wall);
  const RayCaster caster(g);
  const float divergence_mrad = 4.0f;  // footprint radius 1 cm at 5 m
  int ghosts = 0, near_echoes = 0, far_echoes = 0, straddling = 0;
  for (int i = 0; i < 20000; ++i) {
    // Beam centres within ±1.5 cm of the edge at 5 m.
    const float y = -0.015f + 0.03f * static_cast<float>(i % 1000) / 1000.0f;
    const Eigen::Vector3f d = Eigen::Vector3f(5, y, 0).normalized();
    const BeamReturn r = TraceBeam(caster, g, Eigen::Vector3f::Zero(), d, Physics(divergence_mrad),
                                   BeamRandom(4, i / 1000, i % 1000));
    ASSERT_TRUE(r.valid);
    const float x = r.range_m * d.x();
    if (r.tag == kTagMixedEdge) {
      ++ghosts;
      EXPECT_GT(x, 5.0f);
      EXPECT_LT(x, 10.0f);
      // Label by energy majority: a trunk ghost sits nearer the panel.
      EXPECT_EQ(r.surface == panel, x < 7.5f) << "x " << x;
    } else if (r.surface == panel) {
      ++near_echoes;
      EXPECT_NEAR(x, 5.0f, 1e-3f);
    } else {
      ++far_echoes;
      EXPECT_EQ(r.surface, wall);
      EXPECT_NEAR(x, 10.0f, 1e-3f);
    }
    // Footprint radius at 5 m: 5 · tan(2 mrad) = 1 cm.
    if (std::abs(y) < 0.0095f) ++straddling;
  }
  EXPECT_GT(ghosts, 0.1 * straddling);
  // At most kMaxMixedProbability of straddling beams merge.
  EXPECT_LT(ghosts, kMaxMixedProbability * 20000 * (0.02 / 0.03) + 500);
  EXPECT_GT(near_echoes, 5000);
  EXPECT_GT(far_echoes, 5000);
}

TEST(BeamReturnTest, IntensityScale) {
  EXPECT_FLOAT_EQ(EchoIntensity(1, 1, 0), 150);
  EXPECT_FLOAT_EQ(EchoIntensity(1, 1, 25), 75) << "half at 25 m";
  EXPECT_FLOAT_EQ(EchoIntensity(0.5f, -0.3f, 5), 0) << "back-facing gives nothing";
  EXPECT_LE(EchoIntensity(5, 1, 0), 255) << "clamped";
}

}  // namespace
}  // namespace forestinv::sim
