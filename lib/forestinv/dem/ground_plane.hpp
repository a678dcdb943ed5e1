#pragma once
// Planes through ground points: a least-squares plane refitted with the points
// too far above or below it trimmed (so a shrub or a log in the window does not
// tilt it), and a grid of such planes' slopes over wide windows, the regional
// slope the outlier check detrends with.
#include <Eigen/Core>
#include <cstddef>
#include <vector>

namespace forestinv::dem {

struct PlaneFit {
  bool ok = false;      // false with fewer than three inliers or collinear ones
  double height_m = 0;  // at the offsets' origin
  Eigen::Vector2d gradient = Eigen::Vector2d::Zero();  // dz/dx, dz/dy
  size_t inliers = 0;
};

// Fits dz = height + gradient·(dx, dy) to `offsets` (points relative to a
// centre), refitting up to five times with the points more than max_above_m
// above or max_below_m below the plane left out.
PlaneFit FitTrimmedPlane(const std::vector<Eigen::Vector3d>& offsets, double max_above_m, double max_below_m);

// Regional slope per square block of block_m: the trimmed plane of the points
// within window_radius_m of the block centre (an even subsample of at most 96).
class GroundSlopeGrid {
 public:
  GroundSlopeGrid(const std::vector<Eigen::Vector3d>& points, double block_m, double window_radius_m,
                  double max_above_m, double max_below_m);
  // The slope of the block holding (x, y); zero outside the grid or where no
  // plane could be fitted (the check then compares with level ground).
  Eigen::Vector2d At(double x_m, double y_m) const;

 private:
  double x0_m_ = 0, y0_m_ = 0, block_m_ = 1;
  int cols_ = 0, rows_ = 0;
  std::vector<Eigen::Vector2d> gradient_;
};

}  // namespace forestinv::dem
