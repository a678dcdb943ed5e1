#include "forestinv/dem/point_grid.hpp"

#include <algorithm>

#include "forestinv/core/error.hpp"

namespace forestinv::dem {

namespace {

// At most this many cells, or four per point if that is more: a grid much
// sparser than its points only costs memory.
constexpr double kMaxCells = double(int64_t{1} << 22);

}  // namespace

PointGrid::PointGrid(const std::vector<Eigen::Vector3d>& points, double cell_size_m) : points_(&points) {
  if (!(cell_size_m > 0)) throw Error("PointGrid: cell size must be > 0");
  if (points.size() >= std::numeric_limits<uint32_t>::max()) throw Error("PointGrid: too many points");
  if (points.empty()) return;
  double max_x = points[0].x(), max_y = points[0].y();
  min_x_m_ = max_x, min_y_m_ = max_y;
  for (const Eigen::Vector3d& p : points) {
    if (!std::isfinite(p.x()) || !std::isfinite(p.y())) throw Error("PointGrid: non-finite point");
    min_x_m_ = std::min(min_x_m_, p.x()), max_x = std::max(max_x, p.x());
    min_y_m_ = std::min(min_y_m_, p.y()), max_y = std::max(max_y, p.y());
  }
  cell_m_ = cell_size_m;
  const double area = (max_x - min_x_m_ + cell_m_) * (max_y - min_y_m_ + cell_m_);
  const double max_cells = std::max(kMaxCells, 4.0 * static_cast<double>(points.size()));
  if (area / (cell_m_ * cell_m_) > max_cells) cell_m_ = std::sqrt(area / max_cells) * 1.01;
  cols_ = CellCol(max_x) + 1;
  rows_ = CellRow(max_y) + 1;

  // Counting sort by cell: counts, prefix sums, then a stable fill in index order.
  std::vector<uint32_t> cell_of(points.size());
  start_.assign(static_cast<size_t>(cols_) * rows_ + 1, 0);
  for (size_t i = 0; i < points.size(); ++i) {
    const int c = std::min(cols_ - 1, CellCol(points[i].x()));
    const int r = std::min(rows_ - 1, CellRow(points[i].y()));
    cell_of[i] = static_cast<uint32_t>(static_cast<size_t>(r) * cols_ + c);
    ++start_[cell_of[i] + 1];
  }
  for (size_t k = 1; k < start_.size(); ++k) start_[k] += start_[k - 1];
  index_.resize(points.size());
  std::vector<uint32_t> fill(start_.begin(), start_.end() - 1);
  for (size_t i = 0; i < points.size(); ++i) index_[fill[cell_of[i]]++] = static_cast<uint32_t>(i);
}

int64_t PointGrid::Nearest(double x_m, double y_m, double max_distance_m, double* distance_m) const {
  *distance_m = std::numeric_limits<double>::infinity();
  if (index_.empty() || !(max_distance_m >= 0)) return -1;
  // Search square rings of cells outwards from the query's cell; stop once the
  // nearest possible point of the next ring is farther than the best found.
  const int qc = CellCol(x_m), qr = CellRow(y_m);
  const int max_ring = static_cast<int>(std::ceil(max_distance_m / cell_m_)) + 1;
  double best2 = max_distance_m * max_distance_m;
  int64_t best = -1;
  for (int ring = 0; ring <= max_ring; ++ring) {
    // Points in ring k are at least (k − 1) cells away from the query.
    const double reach = (ring - 1) * cell_m_;
    if (ring > 1 && reach * reach > best2) break;
    for (int r = qr - ring; r <= qr + ring; ++r) {
      if (r < 0 || r >= rows_) continue;
      const bool edge_row = r == qr - ring || r == qr + ring;
      const int step = edge_row ? 1 : 2 * ring;
      for (int c = qc - ring; c <= qc + ring; c += std::max(step, 1)) {
        if (c < 0 || c >= cols_) continue;
        const size_t cell = static_cast<size_t>(r) * cols_ + c;
        for (uint32_t k = start_[cell]; k < start_[cell + 1]; ++k) {
          const Eigen::Vector3d& p = (*points_)[index_[k]];
          const double dx = p.x() - x_m, dy = p.y() - y_m, d2 = dx * dx + dy * dy;
          if (d2 < best2 || (d2 == best2 && (best < 0 || index_[k] < best))) {
            best2 = d2;
            best = index_[k];
          }
        }
      }
    }
  }
  if (best >= 0) *distance_m = std::sqrt(best2);
  return best;
}

}  // namespace forestinv::dem
