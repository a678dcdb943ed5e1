#include "forestinv/sim/ground_debris.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <vector>

#include "forestinv/sim/scene_random.hpp"
#include "forestinv/sim/tube_mesh.hpp"

namespace forestinv::sim {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr int kPlacementTries = 30;
constexpr int kLogSides = 12;
constexpr double kLogRingStepM = 0.5;

struct Blob {
  std::vector<Eigen::Vector3d> directions;  // unit vertex directions
  std::vector<Eigen::Vector3i> faces;
};

// Icosahedron subdivided once: 42 vertices, 80 faces, outward winding.
Blob MakeIcosphere() {
  const double phi = (1 + std::sqrt(5.0)) / 2;
  Blob b;
  const double v[12][3] = {{-1, phi, 0}, {1, phi, 0}, {-1, -phi, 0}, {1, -phi, 0},
                           {0, -1, phi}, {0, 1, phi}, {0, -1, -phi}, {0, 1, -phi},
                           {phi, 0, -1}, {phi, 0, 1}, {-phi, 0, -1}, {-phi, 0, 1}};
  for (const auto& p : v) b.directions.push_back(Eigen::Vector3d(p[0], p[1], p[2]).normalized());
  const int f[20][3] = {{0, 11, 5},  {0, 5, 1},  {0, 1, 7},  {0, 7, 10}, {0, 10, 11}, {1, 5, 9}, {5, 11, 4},
                        {11, 10, 2}, {10, 7, 6}, {7, 1, 8},  {3, 9, 4},  {3, 4, 2},   {3, 2, 6}, {3, 6, 8},
                        {3, 8, 9},   {4, 9, 5},  {2, 4, 11}, {6, 2, 10}, {8, 6, 7},   {9, 8, 1}};
  std::map<std::pair<int, int>, int> midpoints;
  const auto midpoint = [&](int a, int c) {
    const auto key = std::make_pair(std::min(a, c), std::max(a, c));
    const auto it = midpoints.find(key);
    if (it != midpoints.end()) return it->second;
    b.directions.push_back((b.directions[a] + b.directions[c]).normalized());
    const int index = static_cast<int>(b.directions.size() - 1);
    midpoints[key] = index;
    return index;
  };
  for (const auto& t : f) {
    const int ab = midpoint(t[0], t[1]), bc = midpoint(t[1], t[2]), ca = midpoint(t[2], t[0]);
    b.faces.emplace_back(t[0], ab, ca);
    b.faces.emplace_back(t[1], bc, ab);
    b.faces.emplace_back(t[2], ca, bc);
    b.faces.emplace_back(ab, bc, ca);
  }
  return b;
}

double PlotAreaHa(const UnderstoryContext& c) {
  return c.options->plot_size_x_m * c.options->plot_size_y_m / 1e4;
}

bool InPlot(const UnderstoryContext& c, const Eigen::Vector2d& p) {
  const Eigen::Vector2d h = c.PlotHalfSize();
  return std::abs(p.x()) <= h.x() && std::abs(p.y()) <= h.y();
}

}  // namespace

void AppendLogs(const UnderstoryContext& c, SceneGeometry* g) {
  SceneRng layout(c.seed, SceneStream::kUnderstoryLayout, static_cast<uint64_t>(SceneStream::kLog));
  const int64_t count = layout.Count(c.options->logs_per_ha * PlotAreaHa(c));
  const uint32_t tag = g->AddTag({SemanticClass::kOther, -1, 0.3f});
  const Eigen::Vector2d half = c.PlotHalfSize();
  for (int64_t i = 0; i < count; ++i) {
    SceneRng rng(c.seed, SceneStream::kLog, static_cast<uint64_t>(i));
    const double radius = rng.Uniform(0.05, 0.2);
    const double length = rng.Uniform(2.0, 8.0);
    Eigen::Vector2d a, b;
    bool ok = false;
    for (int k = 0; k < kPlacementTries && !ok; ++k) {
      const double cy = rng.Uniform(-half.y(), half.y()), cx = rng.Uniform(-half.x(), half.x());  // last-first, as g++ did
      const Eigen::Vector2d centre(cx, cy);
      const double az = rng.Uniform(0, 2 * kPi);
      const Eigen::Vector2d d(std::cos(az), std::sin(az));
      a = centre - 0.5 * length * d;
      b = centre + 0.5 * length * d;
      ok = InPlot(c, a) && InPlot(c, b) && !c.corridor->BlocksSegment(a, b, radius) &&
           !c.HitsStem(a, b, radius, 0.05);
    }
    if (!ok) continue;
    // The log lies along the ground, 30 % of its thickness sunk into litter.
    const int segments = std::max(1, static_cast<int>(std::ceil(length / kLogRingStepM)));
    std::vector<Eigen::Vector3d> centres;
    std::vector<double> radii;
    const double wobble_phase = rng.Uniform(0, 2 * kPi);
    for (int s = 0; s <= segments; ++s) {
      const Eigen::Vector2d p = a + (b - a) * (static_cast<double>(s) / segments);
      centres.emplace_back(p.x(), p.y(), c.terrain->HeightAt(p.x(), p.y()) + 0.7 * radius);
      radii.push_back(radius * (1 + 0.06 * std::sin(1.7 * s + wobble_phase)));
    }
    const Eigen::Vector3d axis = (centres.back() - centres.front()).normalized();
    Tube tube;
    tube.rings = CircularRings(centres, radii, kLogSides);
    tube.segment_tags.assign(segments, tag);
    tube.cap_bottom = tube.cap_top = true;
    tube.bottom_apex = centres.front() - 0.2 * radius * axis;
    tube.top_apex = centres.back() + 0.2 * radius * axis;
    tube.bottom_tag = tube.top_tag = tag;
    AppendTube(tube, g);
  }
}

void AppendRocks(const UnderstoryContext& c, SceneGeometry* g) {
  SceneRng layout(c.seed, SceneStream::kUnderstoryLayout, static_cast<uint64_t>(SceneStream::kRock));
  const int64_t count = layout.Count(c.options->rocks_per_ha * PlotAreaHa(c));
  const uint32_t tag = g->AddTag({SemanticClass::kOther, -1, 0.25f});
  const Blob blob = MakeIcosphere();
  const Eigen::Vector2d half = c.PlotHalfSize();
  for (int64_t i = 0; i < count; ++i) {
    SceneRng rng(c.seed, SceneStream::kRock, static_cast<uint64_t>(i));
    // Log-uniform size: many small stones, few boulders.
    const double radius = std::exp(rng.Uniform(std::log(0.15), std::log(0.6)));
    Eigen::Vector2d xy;
    bool ok = false;
    for (int k = 0; k < kPlacementTries && !ok; ++k) {
      const double ry = rng.Uniform(-half.y(), half.y()), rx = rng.Uniform(-half.x(), half.x());  // last-first, as g++ did
      xy = Eigen::Vector2d(rx, ry);
      ok = !c.corridor->Blocks(xy, radius) && !c.HitsStem(xy, radius, 0.05);
    }
    if (!ok) continue;
    const double flatten = rng.Uniform(0.5, 0.8);
    const Eigen::Matrix3d spin =
        Eigen::AngleAxisd(rng.Uniform(0, 2 * kPi), Eigen::Vector3d::UnitZ()).toRotationMatrix();
    // Irregularity: three random low-order bumps over the sphere.
    std::array<Eigen::Vector3d, 3> bump_dirs;
    std::array<double, 3> bump_freq, bump_phase;
    for (int k = 0; k < 3; ++k) {
      // One draw per statement (argument order is unspecified), last-first as g++ did.
      const double bz = rng.Normal(), by = rng.Normal(), bx = rng.Normal();
      bump_dirs[k] = Eigen::Vector3d(bx, by, bz).normalized();
      bump_freq[k] = rng.Uniform(1.5, 3.5);
      bump_phase[k] = rng.Uniform(0, 2 * kPi);
    }
    const Eigen::Vector3d centre(xy.x(), xy.y(),
                                 c.terrain->HeightAt(xy.x(), xy.y()) + 0.2 * flatten * radius);
    const int first = static_cast<int>(g->vertices.size());
    for (const Eigen::Vector3d& d : blob.directions) {
      double bump = 0;
      for (int k = 0; k < 3; ++k) bump += std::cos(bump_freq[k] * d.dot(bump_dirs[k]) + bump_phase[k]);
      const double r = radius * (1 + 0.18 * bump / 3);
      const Eigen::Vector3d p = spin * Eigen::Vector3d(r * d.x(), r * d.y(), flatten * r * d.z());
      g->AddVertex((centre + p).cast<float>());
    }
    for (const Eigen::Vector3i& f : blob.faces) {
      g->AddIndexedTriangle(first + f[0], first + f[1], first + f[2], tag);
    }
  }
}

}  // namespace forestinv::sim
