#pragma once
// The axis line of a cluster of stem points by principal component analysis:
// the centroid and the direction of largest spread. On a stem piece taller than
// it is wide that direction is the stem axis; the centroid sits on the axis when
// the whole circumference was seen and leans towards the seen side otherwise
// (at most ~0.64 r for half a circumference), the same way for the pieces of
// one stem seen from one path, which is why merging tolerates it.
#include <Eigen/Core>
#include <cstdint>
#include <vector>

namespace forestinv::trees {

struct AxisLine {
  Eigen::Vector3d centroid_m = Eigen::Vector3d::Zero();
  // Unit vector with z ≥ 0. Vertical when the piece is not elongated (see line_like).
  Eigen::Vector3d direction = Eigen::Vector3d::UnitZ();
  // Whether the largest spread clearly dominates (σ1 ≥ 1.5 σ2): only then does
  // `direction` come from the data. A blob has no direction of its own, and
  // since stems are near vertical it is given the vertical.
  bool line_like = false;
  double min_z_m = 0, max_z_m = 0;  // vertical extent of the points
  size_t num_points = 0;

  // Distance of `p` from the line.
  double DistanceTo(const Eigen::Vector3d& p) const;
  // The point of the line at height z_m; the centroid for a horizontal line.
  Eigen::Vector3d AtZ(double z_m) const;
};

// Fits the axis of points[indices]; an empty `indices` gives the default
// AxisLine with num_points 0.
AxisLine FitAxisLine(const std::vector<Eigen::Vector3d>& points, const std::vector<uint32_t>& indices);

}  // namespace forestinv::trees
