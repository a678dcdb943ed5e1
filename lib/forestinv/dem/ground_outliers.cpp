#include "forestinv/dem/ground_outliers.hpp"

#include <tbb/parallel_for.h>

#include <Eigen/Cholesky>
#include <cstdint>

#include "forestinv/dem/point_grid.hpp"

namespace forestinv::dem {

namespace {

// The plane is fitted to at most this many neighbours (an even subsample by
// position in grid order): 48 well-spread points fix three parameters to well
// under noise, and the cost per point stays bounded on dense clouds.
constexpr size_t kMaxFitNeighbours = 48;
// Refits of the trimmed plane; the inlier set usually settles after two.
constexpr int kMaxRefits = 5;

enum Verdict : uint8_t { kKeep, kUnjudged, kAbove, kBelow };

struct Neighbour {
  double dx, dy, dz;  // relative to the point being judged
};

// Height of the lower-envelope plane at the judged point (dx = dy = 0),
// relative to that point's z.
double EnvelopeAtCentre(const std::vector<Neighbour>& nb, std::vector<uint8_t>* inlier,
                        const config::DemOptions& o) {
  inlier->assign(nb.size(), 1);
  double centre = 0;
  for (int iteration = 0; iteration < kMaxRefits; ++iteration) {
    // Normal equations of dz = a + b·dx + c·dy over the inliers.
    Eigen::Matrix3d ata = Eigen::Matrix3d::Zero();
    Eigen::Vector3d atb = Eigen::Vector3d::Zero();
    size_t count = 0;
    for (size_t j = 0; j < nb.size(); ++j) {
      if (!(*inlier)[j]) continue;
      const Eigen::Vector3d row(1.0, nb[j].dx, nb[j].dy);
      ata.noalias() += row * row.transpose();
      atb += row * nb[j].dz;
      ++count;
    }
    if (count < 3) break;
    Eigen::Vector3d plane;
    const Eigen::LDLT<Eigen::Matrix3d> ldlt(ata);
    // Neighbours on one line leave the tilt across it undetermined: fall back
    // to a level plane through their mean.
    if (ldlt.info() != Eigen::Success || ldlt.rcond() < 1e-6) {
      plane = Eigen::Vector3d(atb[0] / static_cast<double>(count), 0, 0);
    } else {
      plane = ldlt.solve(atb);
    }
    centre = plane[0];
    bool changed = false;
    for (size_t j = 0; j < nb.size(); ++j) {
      const double residual = nb[j].dz - (plane[0] + plane[1] * nb[j].dx + plane[2] * nb[j].dy);
      const uint8_t in = residual <= o.max_above_neighbours_m && residual >= -o.max_below_neighbours_m;
      changed = changed || in != (*inlier)[j];
      (*inlier)[j] = in;
    }
    if (!changed) break;
  }
  return centre;
}

}  // namespace

GroundOutlierResult RejectGroundOutliers(const std::vector<Eigen::Vector3d>& points,
                                         const config::DemOptions& options) {
  GroundOutlierResult result;
  if (points.empty()) return result;
  const PointGrid grid(points, options.neighbour_radius_m);
  std::vector<uint8_t> verdict(points.size(), kKeep);
  tbb::parallel_for(tbb::blocked_range<size_t>(0, points.size()), [&](const tbb::blocked_range<size_t>& range) {
    std::vector<size_t> found;
    std::vector<Neighbour> nb;
    std::vector<uint8_t> inlier;
    for (size_t i = range.begin(); i != range.end(); ++i) {
      const Eigen::Vector3d& p = points[i];
      found.clear();
      grid.ForEachWithin(p.x(), p.y(), options.neighbour_radius_m, [&](size_t j) {
        if (j != i) found.push_back(j);
      });
      if (found.size() < static_cast<size_t>(options.min_neighbours)) {
        verdict[i] = kUnjudged;
        continue;
      }
      nb.clear();
      const size_t stride = (found.size() + kMaxFitNeighbours - 1) / kMaxFitNeighbours;
      for (size_t k = 0; k < found.size(); k += stride) {
        const Eigen::Vector3d& q = points[found[k]];
        nb.push_back({q.x() - p.x(), q.y() - p.y(), q.z() - p.z()});
      }
      // The envelope is relative to p.z, so its negation is p's height above it.
      const double height = -EnvelopeAtCentre(nb, &inlier, options);
      if (height > options.max_above_neighbours_m) {
        verdict[i] = kAbove;
      } else if (height < -options.max_below_neighbours_m) {
        verdict[i] = kBelow;
      }
    }
  });
  for (size_t i = 0; i < points.size(); ++i) {
    switch (verdict[i]) {
      case kAbove: ++result.rejected_above; break;
      case kBelow: ++result.rejected_below; break;
      case kUnjudged: ++result.unjudged; result.kept.push_back(points[i]); break;
      default: result.kept.push_back(points[i]); break;
    }
  }
  return result;
}

}  // namespace forestinv::dem
