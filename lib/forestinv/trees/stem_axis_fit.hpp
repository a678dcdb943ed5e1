#pragma once
// The geometry a stem fit works in: the local ground plane under the stem,
// the straight stem axis, and slices cut perpendicular to it.
#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

#include "forestinv/config/fit_dbh_options.hpp"

namespace forestinv::trees {

// The ground under one stem, z = z0 + slope · (xy − origin_xy): a plane is
// what a DEM is across the half metre a stem covers.
struct GroundPlane {
  Eigen::Vector2d origin_xy = Eigen::Vector2d::Zero();
  double z0_m = 0;
  Eigen::Vector2d slope = Eigen::Vector2d::Zero();  // dz/dx, dz/dy
  double ZAt(const Eigen::Vector2d& xy) const { return z0_m + slope.dot(xy - origin_xy); }
};

// Least-squares plane through ground samples (x, y, z_ground); a level plane
// at their median height when they span too small an area to give a slope.
// Requires at least one sample.
GroundPlane FitGroundPlane(const std::vector<Eigen::Vector3d>& ground_samples_m);

// A straight stem axis from its point on the ground upwards. u and v span the
// plane perpendicular to it (u is as close to world x as possible, so that
// for a vertical stem slice coordinates are world x, y).
struct StemAxisLine {
  Eigen::Vector3d base_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d direction = Eigen::Vector3d::UnitZ();
  Eigen::Vector3d u = Eigen::Vector3d::UnitX();
  Eigen::Vector3d v = Eigen::Vector3d::UnitY();

  // The axis through base_m along `direction` (normalised; flipped to point up).
  static StemAxisLine Through(const Eigen::Vector3d& base_m, const Eigen::Vector3d& direction);
  Eigen::Vector3d PointAt(double s_m) const { return base_m + s_m * direction; }
  // The world point at slice coordinates (a, b) of the slice at s_m.
  Eigen::Vector3d FromSlice(double s_m, const Eigen::Vector2d& ab) const {
    return PointAt(s_m) + ab.x() * u + ab.y() * v;
  }
  double LeanDeg() const;
  // The same line, with base_m moved to where it meets the ground plane.
  StemAxisLine OnGround(const GroundPlane& ground) const;
};

// The points within ±thickness_m/2 of PointAt(s_m) along the axis, as
// coordinates (along u, along v) in the plane perpendicular to the axis there.
std::vector<Eigen::Vector2d> CutSlice(const std::vector<Eigen::Vector3d>& points_m, const StemAxisLine& axis,
                                      double s_m, double thickness_m);

struct AxisFit {
  bool valid = false;  // false: fewer than two slice circles, or an implausible lean
  StemAxisLine axis;   // on the ground; vertical through the points when not valid
  int slices_used = 0;
  std::string reason;  // why it is not valid
};

// Circles in slices at axis_min_height_m … axis_max_height_m (every
// axis_step_m) along a first, vertical axis; a line through their centres
// (the worst centre dropped while it is more than a few centimetres off and
// three remain); the same again with slices perpendicular to that line.
// The slices' RANSAC seeds derive from `seed` (the stem's own seed).
AxisFit EstimateStemAxis(const std::vector<Eigen::Vector3d>& points_m, const GroundPlane& ground,
                         const config::FitDbhOptions& options, uint64_t seed);

// A new seed from a seed and a value (a tree_id, a slice number): the
// SplitMix64 finaliser of their combination, so nearby values give unrelated seeds.
uint64_t MixSeed(uint64_t seed, uint64_t value);

}  // namespace forestinv::trees
