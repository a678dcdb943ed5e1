#pragma once
// A budget of map points per coarse cube. Voxel downsampling keeps one point
// per fine voxel, but at 5 cm a survey that keeps passing the same trees
// goes on filling voxels for as long as it runs: crowns are volumes, and
// every pass samples new leaves and new range-noise tails around bark and
// ground. The budget stops that: space is cut into cubes of cube_m, each
// cube admits at most `points` new voxels, and once every cube around the
// path is full the map stops growing. Surfaces (a stem's bark, the ground)
// fill a 0.5 m cube with a few hundred 5 cm voxels, crowns with up to a
// thousand: a budget of a few hundred trims crowns and noise, not surfaces.
#include <Eigen/Core>
#include <cstdint>
#include <unordered_map>

namespace forestinv::odometry {

class CubeBudget {
 public:
  // points 0: no budget (Admit always says yes and counts nothing). Cubes are
  // keyed like the output map's voxels (VoxelKey).
  CubeBudget(double cube_m, uint32_t points);

  // Whether a point that would fill a new voxel at p may: yes while its cube
  // holds fewer than the budget (and then it counts).
  bool Admit(const Eigen::Vector3f& p);
  // Forgets the cubes entirely outside the square |x − cx|, |y − cy| ≤ r
  // (their points were deleted from the map).
  void ForgetOutsideSquare(const Eigen::Vector3f& centre, float r);

  bool enabled() const { return points_ > 0; }
  size_t cubes() const { return count_.size(); }
  // Points refused so far.
  uint64_t refused() const { return refused_; }

 private:
  double cube_m_;
  uint32_t points_;
  std::unordered_map<uint64_t, uint32_t> count_;  // per cube's VoxelKey
  uint64_t refused_ = 0;
};

}  // namespace forestinv::odometry
