#pragma once
// The ground TIN: a Delaunay triangulation of ground points carrying their
// heights, evaluated by linear interpolation inside its triangles and, outside
// its convex hull, at the nearest point of the hull boundary.
#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "forestinv/dem/delaunay.hpp"

namespace forestinv::dem {

class GroundTin {
 public:
  explicit GroundTin(std::vector<Eigen::Vector3d> points);

  bool IsEmpty() const { return delaunay_.IsEmpty(); }
  const Delaunay& delaunay() const { return delaunay_; }
  const std::vector<Eigen::Vector3d>& points() const { return points_; }

  // Where a query falls and what the TIN says there. A caller walking a
  // sequence of nearby queries passes the previous `triangle` back as the hint.
  struct Probe {
    bool inside = false;  // within the convex hull (its boundary included)
    int32_t triangle = 0;  // containing triangle, or the nearest hull edge's ghost
    double z_m = 0;        // inside: the interpolated height; outside: the height
                           // at nearest_xy, the closest point of the hull boundary
    double longest_edge_m = 0;                             // inside only: of the containing triangle
    Eigen::Vector2d nearest_xy = Eigen::Vector2d::Zero();  // outside only
    double hull_distance_m = 0;                            // outside only
  };
  // Requires !IsEmpty().
  Probe At(double x_m, double y_m, int32_t hint) const;

 private:
  std::vector<Eigen::Vector3d> points_;
  Delaunay delaunay_;
};

}  // namespace forestinv::dem
