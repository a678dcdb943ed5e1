#pragma once
// The corridor the simulated platform drives or walks along: a polyline in the
// horizontal plane and a radius. Scene objects that would stand in it (stems,
// saplings, logs, rocks, shrubs) are not placed, so the platform never passes
// through solid geometry.
#include <Eigen/Core>
#include <vector>

namespace forestinv::sim {

class KeepOutCorridor {
 public:
  KeepOutCorridor() = default;  // no corridor: blocks nothing
  // Throws Error when radius_m is negative or not finite.
  KeepOutCorridor(std::vector<Eigen::Vector2d> path_xy_m, double radius_m);

  // Horizontal distance (m) from a point, or from the segment a–b, to the path;
  // +infinity when the path is empty.
  double DistanceToPath(const Eigen::Vector2d& p) const;
  double DistanceToPath(const Eigen::Vector2d& a, const Eigen::Vector2d& b) const;
  // True when a disc of radius object_radius_m at p (or swept along a–b)
  // reaches into the corridor.
  bool Blocks(const Eigen::Vector2d& p, double object_radius_m) const;
  bool BlocksSegment(const Eigen::Vector2d& a, const Eigen::Vector2d& b, double object_radius_m) const;
  double RadiusM() const { return radius_m_; }
  bool Empty() const { return path_.empty(); }

 private:
  // Runs of consecutive path segments with their bounding box, so a query
  // skips far-away parts of a long survey path without testing each segment.
  struct Chunk {
    size_t first, last;  // vertex indices; segments first..last-1 (a lone point when equal)
    Eigen::Vector2d lo, hi;
  };
  double Distance(const Eigen::Vector2d& a, const Eigen::Vector2d& b, double give_up_m) const;

  std::vector<Eigen::Vector2d> path_;
  std::vector<Chunk> chunks_;
  double radius_m_ = 0;
};

}  // namespace forestinv::sim
