#include "forestinv/sim/tree_model.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <optional>

#include "forestinv/sim/stem_mesh.hpp"
#include "forestinv/sim/stem_section.hpp"

namespace forestinv::sim {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180;

// A stem with nothing random left: upright, circular, smooth.
TreeParams PlainStem(double dbh_cm) {
  TreeParams p;
  p.dbh_nominal_cm = dbh_cm;
  p.height_m = 18;
  p.buttress_flare = 0.3;
  p.taper_exponent = 0.7;
  p.with_branches = false;
  p.with_crown = false;
  p.detail_seed = 77;
  return p;
}

// Ramanujan's second approximation to an ellipse perimeter (relative error
// ~1e-10 at these eccentricities).
double EllipsePerimeter(double a, double b) {
  const double h = (a - b) * (a - b) / ((a + b) * (a + b));
  return kPi * (a + b) * (1 + 3 * h / (10 + std::sqrt(4 - 3 * h)));
}

// Möller–Trumbore: distance along the unit ray to the nearest triangle of g.
std::optional<double> CastRay(const SceneGeometry& g, const Eigen::Vector3d& o, const Eigen::Vector3d& d) {
  std::optional<double> best;
  for (const Eigen::Vector3i& t : g.triangles) {
    const Eigen::Vector3d a = g.vertices[t[0]].cast<double>(), b = g.vertices[t[1]].cast<double>(),
                          c = g.vertices[t[2]].cast<double>();
    const Eigen::Vector3d e1 = b - a, e2 = c - a, p = d.cross(e2);
    const double det = e1.dot(p);
    if (std::abs(det) < 1e-14) continue;
    const Eigen::Vector3d s = o - a;
    const double u = s.dot(p) / det;
    if (u < 0 || u > 1) continue;
    const Eigen::Vector3d q = s.cross(e1);
    const double v = d.dot(q) / det;
    if (v < 0 || u + v > 1) continue;
    const double dist = e2.dot(q) / det;
    if (dist > 0 && (!best || dist < *best)) best = dist;
  }
  return best;
}

Eigen::Vector3d AxisDirection(const TreeParams& p) {
  return {std::sin(p.lean_deg * kDeg) * std::cos(p.lean_azimuth_deg * kDeg),
          std::sin(p.lean_deg * kDeg) * std::sin(p.lean_azimuth_deg * kDeg), std::cos(p.lean_deg * kDeg)};
}

// Girth / π (cm) of the mesh cut at arc length s of a straight (unswept) axis.
double DiameterAt(const TreeModel& m, const TreeParams& p, double s) {
  const Eigen::Vector3d d = AxisDirection(p);
  const SectionMeasure sec =
      MeasureSection(m.geometry, 0, m.geometry.triangles.size(), p.base_m + s * d, d, 1.0);
  EXPECT_TRUE(sec.valid) << "no section at " << s;
  return sec.girth_m / kPi * 100;
}

TEST(TreeModelTest, SmoothEllipticalStemHasTheEllipseGirth) {
  for (double lean : {0.0, 8.0}) {
    TreeParams p = PlainStem(30);
    p.ellipticity = 0.2;
    p.ellipse_azimuth_deg = 35;
    p.lean_deg = lean;
    p.lean_azimuth_deg = 110;
    const TreeModel m = BuildTree(p, 1);
    // Equal-area ellipse with minor/major = 0.8 around the nominal 15 cm radius.
    const double r = 0.15, a = r / std::sqrt(0.8), b = r * std::sqrt(0.8);
    const double expected_cm = EllipsePerimeter(a, b) / kPi * 100;
    EXPECT_NEAR(m.truth.dbh_cm, expected_cm, 0.05) << "lean " << lean;
    EXPECT_GT(expected_cm, 30.0);  // an ellipse's girth exceeds the equal-area circle's
  }
}

TEST(TreeModelTest, SmoothCircularStemHasTheNominalDbh) {
  for (double dbh : {14.0, 22.5, 33.0, 60.0}) {
    const TreeModel m = BuildTree(PlainStem(dbh), 1);
    EXPECT_NEAR(m.truth.dbh_cm, dbh, 0.05) << dbh;
  }
}

TEST(TreeModelTest, LeaningStemBreastHeightCentreIsOffsetAlongTheLean) {
  TreeParams p = PlainStem(25);
  p.lean_deg = 10;
  p.lean_azimuth_deg = 60;
  p.ellipticity = 0.08;
  p.bark_roughness_mm = 3;
  p.base_m = Eigen::Vector3d(3, -2, 1.5);
  const TreeModel m = BuildTree(p, 5);
  const Eigen::Vector3d offset = m.truth.breast_height_centre_m - p.base_m;
  EXPECT_NEAR(offset.head<2>().norm(), 1.3 * std::sin(10 * kDeg), 0.003);
  EXPECT_NEAR(std::atan2(offset.y(), offset.x()) / kDeg, 60, 1.0);
  EXPECT_NEAR(offset.z(), 1.3 * std::cos(10 * kDeg), 0.003);
  EXPECT_DOUBLE_EQ(m.truth.lean_deg, 10);
  EXPECT_DOUBLE_EQ(m.truth.z_base_m, 1.5);
}

TEST(TreeModelTest, StemIsClosedAroundItsAxisNearBreastHeight) {
  TreeParams p = PlainStem(28);
  p.lean_deg = 6;
  p.lean_azimuth_deg = 200;
  p.ellipticity = 0.1;
  p.bark_roughness_mm = 4;
  const TreeModel m = BuildTree(p, 1);
  const Eigen::Vector3d axis = AxisDirection(p);
  const Eigen::Vector3d u = axis.cross(Eigen::Vector3d::UnitZ()).normalized(), v = axis.cross(u);
  for (double s : {0.93, 1.3, 1.327, 2.1}) {
    const Eigen::Vector3d origin = p.base_m + s * axis;
    for (int k = 0; k < 90; ++k) {
      const double a = 2 * kPi * (k + 0.37) / 90;
      const auto hit = CastRay(m.geometry, origin, std::cos(a) * u + std::sin(a) * v);
      ASSERT_TRUE(hit.has_value()) << "gap at s " << s << " angle " << a;
      // Radius 14 cm: ellipse ±5 %, bark ±4 mm, flare and taper gain ≤ 3 %.
      EXPECT_GT(*hit, 0.14 * 0.9);
      EXPECT_LT(*hit, 0.14 * 1.15);
    }
  }
}

TEST(TreeModelTest, BarkReliefWidensTheTapeGirthByLessThanTwiceItsAmplitude) {
  TreeParams p = PlainStem(25);
  const double smooth = BuildTree(p, 1).truth.dbh_cm;
  p.bark_roughness_mm = 3;
  const TreeModel rough = BuildTree(p, 1);
  // Relief of zero mean lengthens the outline and the tape rides on the
  // ridges: the girth grows, by at most the 2 × 3 mm of diameter relief.
  EXPECT_GT(rough.truth.dbh_cm, smooth);
  EXPECT_LT(rough.truth.dbh_cm, smooth + 0.6);
  // The relief is in the mesh: breast-height ring radii spread by ~±3 mm.
  double lo = 1, hi = 0;
  for (const Eigen::Vector3f& v : rough.geometry.vertices) {
    if (std::abs(v.z() - 1.3) > 1e-4) continue;
    const double r = std::hypot(double{v.x()}, double{v.y()});
    lo = std::min(lo, r);
    hi = std::max(hi, r);
  }
  EXPECT_GT(hi - lo, 0.002);
  EXPECT_LT(hi - lo, 0.006 + 0.001);
}

TEST(TreeModelTest, TaperAndButtressFlare) {
  TreeParams p = PlainStem(30);
  p.buttress_flare = 0.4;
  const TreeModel m = BuildTree(p, 1);
  const double d0 = DiameterAt(m, p, 0.0), d_bh = DiameterAt(m, p, 1.3);
  const double d5 = DiameterAt(m, p, 5.0), d12 = DiameterAt(m, p, 12.0);
  EXPECT_NEAR(d_bh, 30, 0.05);
  EXPECT_GT(d_bh, d5);
  EXPECT_GT(d5, d12);
  // At the ground: linear taper gain (≤ 10 %) times the flare, normalised to 1.3 m.
  const double length = 0.95 * p.height_m;
  const double gain = 1 + std::min(0.1, 0.7 * 1.3 / (length - 1.3));
  const double flare = 1.4 / (1 + 0.4 * std::exp(-1.3 / 0.3));
  EXPECT_NEAR(d0 / d_bh, gain * flare, 0.01);
  // Above breast height: (L − s)^p / (L − 1.3)^p.
  EXPECT_NEAR(d5 / d_bh, std::pow((length - 5) / (length - 1.3), 0.7), 0.01);
}

TEST(TreeModelTest, MeshResolutionIsFineAtBreastHeight) {
  const TreeModel m = BuildTree(PlainStem(30), 1);
  // Chord sag r(1 − cos(π/n)) ≤ 1.5 mm at r = 15 cm.
  EXPECT_GE(m.stem_sides, 24);
  EXPECT_LE(m.stem_sides, 40);
  EXPECT_LE(0.15 * (1 - std::cos(kPi / m.stem_sides)), 0.0015);
  // Rings every 5 cm from below the ground to 3 m: at least 3.3 / 0.05.
  EXPECT_GE(m.stem_rings, 66);
}

TEST(TreeModelTest, EveryPrimitiveIsTaggedWithTheTree) {
  TreeParams p = PlainStem(28);
  p.with_branches = true;
  p.with_crown = true;
  p.crown_radius_m = 2.4;
  const TreeModel m = BuildTree(p, 17);
  ASSERT_EQ(m.geometry.triangle_tags.size(), m.geometry.triangles.size());
  ASSERT_EQ(m.geometry.sphere_tags.size(), m.geometry.spheres.size());
  int trunk = 0, foliage_triangles = 0;
  for (uint32_t t : m.geometry.triangle_tags) {
    const SurfaceTag& tag = m.geometry.tags[t];
    EXPECT_EQ(tag.tree_id, 17);
    ASSERT_TRUE(tag.semantic_class == SemanticClass::kTrunk || tag.semantic_class == SemanticClass::kFoliage);
    trunk += tag.semantic_class == SemanticClass::kTrunk;
    foliage_triangles += tag.semantic_class == SemanticClass::kFoliage;
    EXPECT_GT(tag.reflectivity, 0.2f);
    EXPECT_LT(tag.reflectivity, 0.7f);
  }
  EXPECT_GT(trunk, 1000);
  EXPECT_GT(foliage_triangles, 0);  // the thin stem top is twig, not trunk
  for (uint32_t t : m.geometry.sphere_tags) {
    EXPECT_EQ(m.geometry.tags[t].semantic_class, SemanticClass::kFoliage);
    EXPECT_EQ(m.geometry.tags[t].tree_id, 17);
  }
  EXPECT_GT(m.geometry.spheres.size(), 1000u);
  EXPECT_LT(m.geometry.spheres.size(), 10000u);
  // Crown top: the tree's height.
  EXPECT_NEAR(m.truth.height_m, p.height_m, 0.03 * p.height_m);
  EXPECT_LE(m.truth.height_m, p.height_m + 1e-3);
}

TEST(TreeModelTest, BigBranchesLeaveTheStemInTheCrownAsTrunk) {
  TreeParams p = PlainStem(32);
  p.with_branches = true;
  p.crown_radius_m = 2.6;
  const TreeModel m = BuildTree(p, 1);
  const double crown_base = p.crown_base_fraction * p.height_m;
  int far_trunk = 0;
  for (size_t i = 0; i < m.geometry.triangles.size(); ++i) {
    if (m.geometry.tags[m.geometry.triangle_tags[i]].semantic_class != SemanticClass::kTrunk) continue;
    const Eigen::Vector3f v = m.geometry.vertices[m.geometry.triangles[i][0]];
    if (v.z() < crown_base - 0.5) continue;
    if (std::hypot(v.x(), v.y()) > 0.3) ++far_trunk;
  }
  EXPECT_GT(far_trunk, 20);
}

TEST(TreeModelTest, ForkedStemHasTwoDivergingLeaders) {
  TreeParams p = PlainStem(30);
  p.forked = true;
  p.fork_arc_fraction = 0.5;
  const TreeModel m = BuildTree(p, 1);
  EXPECT_TRUE(m.truth.forked);
  // Three metres above the fork the wood is in two places either side of the
  // axis, not on it.
  const double z = 0.5 * 0.95 * p.height_m + 3;
  Eigen::Vector2d sum = Eigen::Vector2d::Zero();
  double farthest = 0;
  int n = 0;
  for (const Eigen::Vector3f& v : m.geometry.vertices) {
    if (std::abs(v.z() - z) > 0.15) continue;
    farthest = std::max(farthest, std::hypot(double{v.x()}, double{v.y()}));
    sum += v.head<2>().cast<double>();
    ++n;
  }
  ASSERT_GT(n, 0);
  EXPECT_GT(farthest, 3 * std::tan(10 * kDeg));
  EXPECT_LT((sum / n).norm(), farthest);  // both sides: the mean lies between them
  EXPECT_NEAR(m.truth.dbh_cm, 30, 0.05);  // below the fork nothing changes
}

TEST(TreeModelTest, DrawnParametersStayInTheirRanges) {
  config::SceneOptions o;
  o.fork_fraction = 0.5;
  SceneRng rng(9, SceneStream::kTree, 1);
  int forked = 0;
  for (int i = 0; i < 400; ++i) {
    const TreeParams p = DrawTreeParams(o, Eigen::Vector3d(1, 2, 3), &rng);
    EXPECT_GE(p.dbh_nominal_cm, o.dbh_min_cm);
    EXPECT_LE(p.dbh_nominal_cm, o.dbh_max_cm);
    EXPECT_GE(p.lean_deg, 0);
    EXPECT_LE(p.lean_deg, o.lean_max_deg);
    EXPECT_LE(p.sweep_m, o.sweep_max_m);
    EXPECT_LE(p.ellipticity, o.ellipticity_max);
    EXPECT_LE(p.buttress_flare, o.buttress_flare);
    EXPECT_GE(p.fork_arc_fraction, 0.4);
    EXPECT_LE(p.fork_arc_fraction, 0.7);
    EXPECT_GT(p.crown_radius_m, 1.0);
    forked += p.forked;
  }
  EXPECT_NEAR(forked, 200, 40);
}

TEST(TreeModelTest, SameParametersSameGeometry) {
  config::SceneOptions o;
  SceneRng rng(4, SceneStream::kTree, 1);
  TreeParams p = DrawTreeParams(o, Eigen::Vector3d::Zero(), &rng);
  p.forked = true;
  const TreeModel a = BuildTree(p, 2), b = BuildTree(p, 2);
  ASSERT_EQ(a.geometry.vertices.size(), b.geometry.vertices.size());
  ASSERT_EQ(a.geometry.spheres.size(), b.geometry.spheres.size());
  for (size_t i = 0; i < a.geometry.vertices.size(); ++i) {
    ASSERT_EQ(a.geometry.vertices[i], b.geometry.vertices[i]);
  }
  for (size_t i = 0; i < a.geometry.spheres.size(); ++i) {
    ASSERT_EQ(a.geometry.spheres[i], b.geometry.spheres[i]);
  }
  EXPECT_EQ(a.truth.dbh_cm, b.truth.dbh_cm);
}

}  // namespace
}  // namespace forestinv::sim
