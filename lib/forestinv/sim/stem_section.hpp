#pragma once
// Measures a stem the way a forester's diameter tape does: cut the stem mesh
// with a plane, take the convex hull of the cut (a tape bridges furrows) and
// report its perimeter. Used to record the true DBH from the geometry that was
// actually generated, not from a nominal radius.
#include <Eigen/Core>
#include <cstddef>

#include "forestinv/sim/scene_geometry.hpp"

namespace forestinv::sim {

struct SectionMeasure {
  bool valid = false;                                    // at least three non-collinear cut points
  double girth_m = 0;                                    // perimeter of the convex hull of the cut
  double area_m2 = 0;                                    // area enclosed by the hull
  Eigen::Vector3d centroid_m = Eigen::Vector3d::Zero();  // area centroid of the hull (world)
  int num_points = 0;                                    // cut points found
};

// Cuts triangles [first_triangle, end_triangle) of `geometry` with the plane
// through plane_point_m with normal plane_normal, keeping cut points within
// max_distance_m of plane_point_m (so other parts of the same mesh that the
// infinite plane happens to cross are ignored).
SectionMeasure MeasureSection(const SceneGeometry& geometry, size_t first_triangle, size_t end_triangle,
                              const Eigen::Vector3d& plane_point_m, const Eigen::Vector3d& plane_normal,
                              double max_distance_m);

}  // namespace forestinv::sim
