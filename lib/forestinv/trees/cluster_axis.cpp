#include "forestinv/trees/cluster_axis.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>

namespace forestinv::trees {

namespace {

// σ1/σ2 above which the first principal direction is trusted as an axis.
constexpr double kMinElongation = 1.5;
// A line this close to horizontal (|direction.z| below it) has no useful AtZ.
constexpr double kMinVerticalComponent = 1e-3;

}  // namespace

double AxisLine::DistanceTo(const Eigen::Vector3d& p) const {
  const Eigen::Vector3d d = p - centroid_m;
  return (d - d.dot(direction) * direction).norm();
}

Eigen::Vector3d AxisLine::AtZ(double z_m) const {
  if (std::abs(direction.z()) < kMinVerticalComponent) return centroid_m;
  return centroid_m + direction * ((z_m - centroid_m.z()) / direction.z());
}

AxisLine FitAxisLine(const std::vector<Eigen::Vector3d>& points, const std::vector<uint32_t>& indices) {
  AxisLine line;
  if (indices.empty()) return line;
  line.num_points = indices.size();
  // Moments about the first point: map coordinates may be UTM (1e5–1e6 m), where
  // a raw sum of squares would lose the centimetres.
  const Eigen::Vector3d ref = points[indices[0]];
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  line.min_z_m = line.max_z_m = ref.z();
  for (uint32_t i : indices) {
    sum += points[i] - ref;
    line.min_z_m = std::min(line.min_z_m, points[i].z());
    line.max_z_m = std::max(line.max_z_m, points[i].z());
  }
  const Eigen::Vector3d mean = sum / static_cast<double>(indices.size());
  line.centroid_m = ref + mean;
  if (indices.size() < 3) return line;
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (uint32_t i : indices) {
    const Eigen::Vector3d d = points[i] - ref - mean;
    cov += d * d.transpose();
  }
  cov /= static_cast<double>(indices.size());
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(cov);
  // Eigenvalues ascending: index 2 is the largest spread, 1 the second.
  const double var1 = std::max(eig.eigenvalues()(2), 0.0);
  const double var2 = std::max(eig.eigenvalues()(1), 0.0);
  line.line_like = var1 > 0 && var1 >= kMinElongation * kMinElongation * var2;
  if (line.line_like) {
    Eigen::Vector3d dir = eig.eigenvectors().col(2).normalized();
    if (dir.z() < 0) dir = -dir;
    line.direction = dir;
  }
  return line;
}

}  // namespace forestinv::trees
