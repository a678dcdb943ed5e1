#include "forestinv/odometry/cube_budget.hpp"

#include <cmath>
#include <iterator>

#include "forestinv/core/error.hpp"

namespace forestinv::odometry {
namespace {

constexpr int64_t kOffset = int64_t{1} << 20;
constexpr int64_t kMask = (int64_t{1} << 21) - 1;

}  // namespace

CubeBudget::CubeBudget(double cube_m, uint32_t points) : cube_m_(cube_m), points_(points) {
  if (points_ > 0 && !(cube_m_ > 0)) throw Error("odometry: the map's budget cube must be larger than 0 m");
}

uint64_t CubeBudget::Key(int64_t ix, int64_t iy, int64_t iz) {
  // 21 bits per axis (±2^20 cubes: ±500 km at 0.5 m); farther cubes wrap,
  // which only merges two cubes' budgets.
  return (static_cast<uint64_t>((ix + kOffset) & kMask) << 42) | (static_cast<uint64_t>((iy + kOffset) & kMask) << 21) |
         static_cast<uint64_t>((iz + kOffset) & kMask);
}

bool CubeBudget::Admit(const Eigen::Vector3f& p) {
  if (points_ == 0) return true;
  const uint64_t key = Key(static_cast<int64_t>(std::floor(p.x() / cube_m_)),
                           static_cast<int64_t>(std::floor(p.y() / cube_m_)),
                           static_cast<int64_t>(std::floor(p.z() / cube_m_)));
  uint32_t& n = count_[key];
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
    // The cube's x and y index back from the key.
    const int64_t ix = static_cast<int64_t>((it->first >> 42) & kMask) - kOffset;
    const int64_t iy = static_cast<int64_t>((it->first >> 21) & kMask) - kOffset;
    const double x0 = static_cast<double>(ix) * cube_m_, y0 = static_cast<double>(iy) * cube_m_;
    const bool outside = x0 + cube_m_ < centre.x() - r || x0 > centre.x() + r || y0 + cube_m_ < centre.y() - r ||
                         y0 > centre.y() + r;
    it = outside ? count_.erase(it) : std::next(it);
  }
}

}  // namespace forestinv::odometry
