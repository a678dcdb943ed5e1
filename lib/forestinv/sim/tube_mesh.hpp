#pragma once
// Meshing of tube-like shapes (stems, leaders, branches, saplings, logs): a
// sequence of rings with the same number of points, joined by quads split in
// two triangles, optionally closed by a cone to an apex at either end.
#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "forestinv/sim/scene_geometry.hpp"

namespace forestinv::sim {

using Ring = std::vector<Eigen::Vector3d>;

struct Tube {
  // Each ring ordered counter-clockwise seen from the tube's far end, so the
  // triangles face outwards.
  std::vector<Ring> rings;
  std::vector<uint32_t> segment_tags;  // rings.size() − 1: tag of the band between ring i and i + 1
  bool cap_bottom = false, cap_top = false;
  Eigen::Vector3d bottom_apex = Eigen::Vector3d::Zero(), top_apex = Eigen::Vector3d::Zero();
  uint32_t bottom_tag = 0, top_tag = 0;
};

// Appends the tube with shared vertices. Returns the index of its first triangle.
size_t AppendTube(const Tube& tube, SceneGeometry* geometry);

// Rings of a circular tube around the polyline `centres` with radii[i], using
// parallel-transported frames (no twist between rings). Points on a ring of
// radius r sit at r·(π/n)/sin(π/n), so the polygon has the circle's girth.
std::vector<Ring> CircularRings(const std::vector<Eigen::Vector3d>& centres, const std::vector<double>& radii,
                                int sides);

// (π/n)/sin(π/n): scale that gives a regular n-gon the perimeter of its circle.
double PolygonGirthScale(int sides);

// Any unit vector perpendicular to the unit vector `axis`, chosen stably.
Eigen::Vector3d PerpendicularTo(const Eigen::Vector3d& axis);

}  // namespace forestinv::sim
