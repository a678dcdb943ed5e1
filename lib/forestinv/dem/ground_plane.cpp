#include "forestinv/dem/ground_plane.hpp"

#include <tbb/parallel_for.h>

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>

#include "forestinv/dem/point_grid.hpp"

namespace forestinv::dem {

namespace {

constexpr int kMaxRefits = 5;
constexpr size_t kMaxSlopePoints = 96;
// Blocks beyond this count make the grid coarser (memory, not accuracy).
constexpr double kMaxBlocks = 4e6;

}  // namespace

PlaneFit FitTrimmedPlane(const std::vector<Eigen::Vector3d>& offsets, double max_above_m, double max_below_m) {
  PlaneFit fit;
  std::vector<uint8_t> inlier(offsets.size(), 1);
  for (int iteration = 0; iteration < kMaxRefits; ++iteration) {
    // Normal equations of dz = a + b·dx + c·dy over the inliers.
    Eigen::Matrix3d ata = Eigen::Matrix3d::Zero();
    Eigen::Vector3d atb = Eigen::Vector3d::Zero();
    size_t count = 0;
    for (size_t j = 0; j < offsets.size(); ++j) {
      if (!inlier[j]) continue;
      const Eigen::Vector3d row(1.0, offsets[j].x(), offsets[j].y());
      ata.noalias() += row * row.transpose();
      atb += row * offsets[j].z();
      ++count;
    }
    if (count < 3) break;
    const Eigen::LDLT<Eigen::Matrix3d> ldlt(ata);
    // Collinear points leave the tilt across their line undetermined.
    if (ldlt.info() != Eigen::Success || ldlt.rcond() < 1e-6) break;
    const Eigen::Vector3d plane = ldlt.solve(atb);
    fit.ok = true;
    fit.height_m = plane[0];
    fit.gradient = plane.tail<2>();
    fit.inliers = count;
    bool changed = false;
    for (size_t j = 0; j < offsets.size(); ++j) {
      const double residual = offsets[j].z() - (plane[0] + plane[1] * offsets[j].x() + plane[2] * offsets[j].y());
      const uint8_t in = residual <= max_above_m && residual >= -max_below_m;
      changed = changed || in != inlier[j];
      inlier[j] = in;
    }
    if (!changed) break;
  }
  return fit;
}

GroundSlopeGrid::GroundSlopeGrid(const std::vector<Eigen::Vector3d>& points, double block_m,
                                 double window_radius_m, double max_above_m, double max_below_m) {
  if (points.empty()) return;
  double x1 = points[0].x(), y1 = points[0].y();
  x0_m_ = x1, y0_m_ = y1;
  for (const Eigen::Vector3d& p : points) {
    x0_m_ = std::min(x0_m_, p.x()), x1 = std::max(x1, p.x());
    y0_m_ = std::min(y0_m_, p.y()), y1 = std::max(y1, p.y());
  }
  block_m_ = std::max(block_m, std::sqrt((x1 - x0_m_ + block_m) * (y1 - y0_m_ + block_m) / kMaxBlocks));
  cols_ = static_cast<int>((x1 - x0_m_) / block_m_) + 1;
  rows_ = static_cast<int>((y1 - y0_m_) / block_m_) + 1;
  gradient_.assign(static_cast<size_t>(cols_) * rows_, Eigen::Vector2d::Zero());
  const PointGrid grid(points, window_radius_m / 2);
  tbb::parallel_for(tbb::blocked_range<int>(0, rows_), [&](const tbb::blocked_range<int>& rows) {
    std::vector<size_t> found;
    std::vector<Eigen::Vector3d> offsets;
    for (int r = rows.begin(); r != rows.end(); ++r) {
      for (int c = 0; c < cols_; ++c) {
        const double cx = x0_m_ + (c + 0.5) * block_m_, cy = y0_m_ + (r + 0.5) * block_m_;
        found.clear();
        grid.ForEachWithin(cx, cy, window_radius_m, [&](size_t j) { found.push_back(j); });
        if (found.size() < 3) continue;
        const size_t stride = (found.size() + kMaxSlopePoints - 1) / kMaxSlopePoints;
        offsets.clear();
        for (size_t k = 0; k < found.size(); k += stride) {
          offsets.push_back(points[found[k]] - Eigen::Vector3d(cx, cy, points[found[0]].z()));
        }
        const PlaneFit fit = FitTrimmedPlane(offsets, max_above_m, max_below_m);
        if (fit.ok) gradient_[static_cast<size_t>(r) * cols_ + c] = fit.gradient;
      }
    }
  });
}

Eigen::Vector2d GroundSlopeGrid::At(double x_m, double y_m) const {
  const double fc = std::floor((x_m - x0_m_) / block_m_), fr = std::floor((y_m - y0_m_) / block_m_);
  if (!(fc >= 0 && fr >= 0 && fc < cols_ && fr < rows_)) return Eigen::Vector2d::Zero();
  return gradient_[static_cast<size_t>(fr) * cols_ + static_cast<size_t>(fc)];
}

}  // namespace forestinv::dem
