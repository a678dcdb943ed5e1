#pragma once
// The axis line of a cluster of stem points. Its direction is the principal
// component of largest spread: on a stem piece taller than it is wide, the stem
// axis. The point it passes through is the centre of the circle fitted to the
// points projected along that direction, when the projection is a plausible,
// well-covered stem section: a survey sees most stems from one side, and the centroid of a
// one-sided piece sits up to ~0.64 r off the axis towards the seen side (half a
// circumference), differently for pieces seen from different places. The
// centroid is kept when no circle fits (a blob, a flat arc).
#include <Eigen/Core>
#include <cstdint>
#include <vector>

namespace forestinv::trees {

struct AxisLine {
  // A point of the axis at the points' mean height: the circle centre, or the centroid.
  Eigen::Vector3d centroid_m = Eigen::Vector3d::Zero();
  // Unit vector with z ≥ 0. Vertical when the piece is not elongated (see line_like).
  Eigen::Vector3d direction = Eigen::Vector3d::UnitZ();
  // Whether the largest spread clearly dominates (σ1 ≥ 1.5 σ2): only then does
  // `direction` come from the data. A blob has no direction of its own, and
  // since stems are near vertical it is given the vertical.
  bool line_like = false;
  // Radius of the fitted section (m); 0 when the centroid was kept.
  double radius_m = 0;
  double min_z_m = 0, max_z_m = 0;  // vertical extent of the points
  size_t num_points = 0;

  // Distance of `p` from the line.
  double DistanceTo(const Eigen::Vector3d& p) const;
  // The point of the line at height z_m; the centroid for a horizontal line.
  Eigen::Vector3d AtZ(double z_m) const;
};

// The centre of the section of points[indices] across `direction` (unit): the
// centre of the circle fitted to the points projected along it, placed at the
// points' mean position along `direction`; the centroid when no circle is
// accepted (see FitAxisLine). *radius_m (when not null) gets the radius, or 0.
Eigen::Vector3d SectionCentre(const std::vector<Eigen::Vector3d>& points, const std::vector<uint32_t>& indices,
                              const Eigen::Vector3d& direction, double min_radius_m, double max_radius_m,
                              double* radius_m = nullptr);

// Fits the axis of points[indices]; an empty `indices` gives the default
// AxisLine with num_points 0. A section circle is accepted when it has at least
// 10 points covering at least 120° of it, a radius in [min_radius_m,
// max_radius_m] and an RMS residual below a quarter of its radius and 3 cm.
AxisLine FitAxisLine(const std::vector<Eigen::Vector3d>& points, const std::vector<uint32_t>& indices,
                     double min_radius_m = 0.02, double max_radius_m = 0.6);

}  // namespace forestinv::trees
