#include "forestinv/sim/crown.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>

#include "forestinv/core/error.hpp"

namespace forestinv::sim {
namespace {

constexpr double kPi = 3.14159265358979323846;

TEST(CrownTest, EnvelopeShapes) {
  const CrownShape birch{Species::kBirch, 8, 18, 2.5};
  const CrownShape conifer{Species::kConifer, 8, 18, 2.5};
  double birch_widest = 0, birch_widest_h = 0, conifer_widest = 0, conifer_widest_h = 0;
  for (double h = 8; h <= 18; h += 0.01) {
    if (birch.RadiusAt(h) > birch_widest) birch_widest = birch.RadiusAt(h), birch_widest_h = h;
    if (conifer.RadiusAt(h) > conifer_widest) conifer_widest = conifer.RadiusAt(h), conifer_widest_h = h;
  }
  EXPECT_NEAR(birch_widest, 2.5, 1e-3);
  EXPECT_NEAR(conifer_widest, 2.5, 1e-3);
  EXPECT_NEAR(birch_widest_h, 8 + 0.42 * 10, 0.3);  // ovoid: below mid-crown
  EXPECT_NEAR(conifer_widest_h, 9, 0.05);           // cone: near the base
  EXPECT_NEAR(conifer.RadiusAt(13.5), 2.5 * 0.45 / 0.9, 1e-9);
  EXPECT_EQ(birch.RadiusAt(7.9), 0);
  EXPECT_EQ(birch.RadiusAt(18.1), 0);
  // An ellipse of revolution would hold 2/3·π·R²·L; the warped one is close.
  EXPECT_NEAR(birch.VolumeM3(), 2.0 / 3 * kPi * 2.5 * 2.5 * 10, 0.1 * 2.0 / 3 * kPi * 62.5);
  // The cone (with its rounded base) holds about a third of the cylinder.
  EXPECT_NEAR(conifer.VolumeM3(), kPi * 2.5 * 2.5 * 10 / 3, 0.2 * kPi * 62.5 / 3);
}

TEST(CrownTest, SpheresFillTheEnvelopeAroundTheAxisAtAVolumeDensity) {
  const Eigen::Vector3d base(2, 3, 1);
  const StemAxis axis(base, Eigen::Vector3d(0.1, 0, 1).normalized(), 17, 0.05, Eigen::Vector3d::UnitY());
  for (Species species : {Species::kBirch, Species::kConifer}) {
    const CrownShape crown{species, 8, 18, 2.2};
    SceneGeometry g;
    const uint32_t tag = g.AddTag({SemanticClass::kFoliage, 4, 0.45f});
    const CrownStats stats = AppendCrown(crown, axis, tag, 3, &g);
    EXPECT_EQ(static_cast<int>(g.spheres.size()), stats.clumps + stats.twig_spheres);
    EXPECT_NEAR(stats.clumps, 28 * crown.VolumeM3(), 1.0);
    EXPECT_GT(stats.twig_spheres, stats.clumps / 25);
    double mean_r = 0;
    for (const Eigen::Vector4f& s : g.spheres) {
      const double h = s.z() - base.z();
      const Eigen::Vector3d on_axis = axis.PointAt(axis.ParamAtHeight(h));
      const double off = std::hypot(s.x() - on_axis.x(), s.y() - on_axis.y());
      EXPECT_LE(off, crown.RadiusAt(h) + 1e-3);
      EXPECT_LE(s.z() + s.w(), base.z() + 18 + 1e-3);
      EXPECT_GE(s.w(), 0.008 - 1e-6);
      EXPECT_LE(s.w(), 0.12 + 1e-6);
      mean_r += s.w() / g.spheres.size();
    }
    EXPECT_GT(mean_r, 0.03);
    EXPECT_LT(mean_r, 0.08);
  }
}

TEST(CrownTest, SpeciesNamesParse) {
  EXPECT_EQ(ParseSpecies("birch"), Species::kBirch);
  EXPECT_EQ(ParseSpecies("conifer"), Species::kConifer);
  try {
    ParseSpecies("oak");
    FAIL();
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), ::testing::HasSubstr("species"));
  }
}

}  // namespace
}  // namespace forestinv::sim
