#include "forestinv/odometry/cube_budget.hpp"

#include <iterator>

#include "forestinv/core/error.hpp"
#include "forestinv/odometry/voxel_grid.hpp"

namespace forestinv::odometry {

CubeBudget::CubeBudget(double cube_m, uint32_t points) : cube_m_(cube_m), points_(points) {
  if (points_ > 0 && !(cube_m_ > 0)) throw Error("odometry: the map's budget cube must be larger than 0 m");
}

bool CubeBudget::Admit(const Eigen::Vector3f& p) {
  if (points_ == 0) return true;
  uint32_t& n = count_[VoxelKey(p.cast<double>(), cube_m_)];
  if (n >= points_) {
    ++refused_;
    return false;
  }
  ++n;
  return true;
}

void CubeBudget::ForgetOutsideSquare(const Eigen::Vector3f& centre, float r) {
  if (points_ == 0) return;
  for (auto it = count_.begin(); it != count_.end();) {
    const Eigen::Vector3i v = VoxelOfKey(it->first);
    const double x0 = v.x() * cube_m_, y0 = v.y() * cube_m_;
    const bool outside = x0 + cube_m_ < centre.x() - r || x0 > centre.x() + r || y0 + cube_m_ < centre.y() - r ||
                         y0 > centre.y() + r;
    it = outside ? count_.erase(it) : std::next(it);
  }
}

}  // namespace forestinv::odometry
