#include "forestinv/trees/cluster_axis.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>

#include "forestinv/trees/slice_circles.hpp"

namespace forestinv::trees {

namespace {

// σ1/σ2 above which the first principal direction is trusted as an axis.
constexpr double kMinElongation = 1.5;
// A line this close to horizontal (|direction.z| below it) has no useful AtZ.
constexpr double kMinVerticalComponent = 1e-3;
// A section circle is trusted with this many points and an RMS below both limits.
constexpr size_t kMinCirclePoints = 10;
constexpr double kMaxCircleRmsShare = 0.25;
constexpr double kMaxCircleRmsM = 0.03;
// ...and the points cover at least this much of its circumference: the centre
// of a shorter arc (one scan line across a stem) is poorly determined.
constexpr double kMinArcDeg = 120.0;
constexpr double kPi = 3.14159265358979323846;

// Degrees of the circle around `centre` covered by `section`: 360 minus the
// largest angular gap between consecutive points.
double ArcCoverageDeg(const std::vector<Eigen::Vector2d>& section, const Eigen::Vector2d& centre) {
  std::vector<double> angle;
  angle.reserve(section.size());
  for (const auto& p : section) angle.push_back(std::atan2(p.y() - centre.y(), p.x() - centre.x()));
  std::sort(angle.begin(), angle.end());
  double gap = angle.front() + 2 * kPi - angle.back();
  for (size_t k = 1; k < angle.size(); ++k) gap = std::max(gap, angle[k] - angle[k - 1]);
  return 360.0 - gap * 180.0 / kPi;
}

}  // namespace

double AxisLine::DistanceTo(const Eigen::Vector3d& p) const {
  const Eigen::Vector3d d = p - centroid_m;
  return (d - d.dot(direction) * direction).norm();
}

Eigen::Vector3d AxisLine::AtZ(double z_m) const {
  if (std::abs(direction.z()) < kMinVerticalComponent) return centroid_m;
  return centroid_m + direction * ((z_m - centroid_m.z()) / direction.z());
}

Eigen::Vector3d SectionCentre(const std::vector<Eigen::Vector3d>& points, const std::vector<uint32_t>& indices,
                              const Eigen::Vector3d& direction, double min_radius_m, double max_radius_m,
                              double* radius_m) {
  if (radius_m) *radius_m = 0;
  if (indices.empty()) return Eigen::Vector3d::Zero();
  // About the first point, for UTM-sized coordinates (see FitAxisLine).
  const Eigen::Vector3d ref = points[indices[0]];
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  for (uint32_t i : indices) sum += points[i] - ref;
  const Eigen::Vector3d mean = sum / static_cast<double>(indices.size());
  const Eigen::Vector3d centroid = ref + mean;
  if (indices.size() < kMinCirclePoints) return centroid;
  // The plane across the axis, in a basis (u, v).
  const Eigen::Vector3d& d = direction;
  const Eigen::Vector3d u =
      (std::abs(d.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY()).cross(d).cross(d).normalized();
  const Eigen::Vector3d v = d.cross(u);
  std::vector<Eigen::Vector2d> section;
  section.reserve(indices.size());
  for (uint32_t i : indices) {
    const Eigen::Vector3d q = points[i] - ref - mean;
    section.emplace_back(q.dot(u), q.dot(v));
  }
  const SliceCircle circle = FitSliceCircle(section);
  if (!circle.valid || circle.radius_m < min_radius_m || circle.radius_m > max_radius_m ||
      circle.rms_m > std::min(kMaxCircleRmsM, kMaxCircleRmsShare * circle.radius_m) ||
      ArcCoverageDeg(section, circle.centre_m) < kMinArcDeg) {
    return centroid;
  }
  if (radius_m) *radius_m = circle.radius_m;
  return centroid + circle.centre_m.x() * u + circle.centre_m.y() * v;
}

AxisLine FitAxisLine(const std::vector<Eigen::Vector3d>& points, const std::vector<uint32_t>& indices,
                     double min_radius_m, double max_radius_m) {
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

  line.centroid_m = SectionCentre(points, indices, line.direction, min_radius_m, max_radius_m, &line.radius_m);
  return line;
}

}  // namespace forestinv::trees
