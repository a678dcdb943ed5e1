#include "forestinv/odometry/point_to_plane_icp.hpp"

#include <tbb/parallel_for.h>

#include <Eigen/Cholesky>
#include <Eigen/Geometry>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>

#include "forestinv/odometry/scan_registration.hpp"
#include "forestinv/odometry/so3.hpp"

namespace forestinv::odometry {

namespace {

using Vector6 = Eigen::Matrix<double, 6, 1>;
using Matrix6 = Eigen::Matrix<double, 6, 6>;

struct Correspondence {
  bool found = false;
  Eigen::Vector3d point = Eigen::Vector3d::Zero();  // source point in the target frame
  Eigen::Vector3d normal = Eigen::Vector3d::Zero();
  double offset = 0;
  double residual_m = 0;
};

// Each source point's plane among its nearest target points (search = true),
// or the planes found before with the residuals at the new pose.
void Match(const std::vector<Eigen::Vector3f>& source, const IkdTree& target, const Eigen::Isometry3d& pose,
           const PointToPlaneOptions& o, bool search, std::vector<Correspondence>* out) {
  const float reach = static_cast<float>(o.plane_max_neighbour_distance_m);
  tbb::parallel_for(tbb::blocked_range<size_t>(0, source.size(), 256), [&](const tbb::blocked_range<size_t>& r) {
    std::vector<IkdNeighbour> neighbours;
    Plane plane;
    for (size_t i = r.begin(); i != r.end(); ++i) {
      Correspondence& c = (*out)[i];
      c.point = pose * source[i].cast<double>();
      if (search) {
        target.KNearest(c.point.cast<float>(), o.plane_neighbours, &neighbours, reach);
        c.found = neighbours.size() == static_cast<size_t>(o.plane_neighbours) && FitPlane(neighbours, &plane) &&
                  plane.thickness_m <= o.plane_max_thickness_m;
        if (!c.found) continue;
        c.normal = plane.normal;
        c.offset = plane.offset;
      }
      if (c.found) c.residual_m = c.normal.dot(c.point) + c.offset;
    }
  });
}

// True when `pose` is within the re-search distances of `searched_at` over
// the source's extent (a rotation moves the farthest point most).
bool NearSearch(const Eigen::Isometry3d& pose, const Eigen::Isometry3d& searched_at, double extent_m,
                const PointToPlaneOptions& o) {
  const Eigen::Isometry3d d = searched_at.inverse() * pose;
  const double angle = Eigen::AngleAxisd(d.linear()).angle();
  return d.translation().norm() + angle * extent_m <= o.research_distance_m;
}

}  // namespace

PointToPlaneResult RegisterPointToPlane(const std::vector<Eigen::Vector3f>& source, const IkdTree& target,
                                        const Eigen::Isometry3d& guess, const PointToPlaneOptions& o) {
  PointToPlaneResult result;
  result.num_points = source.size();
  result.target_from_source = guess;
  if (source.empty() || target.size() == 0) return result;
  std::vector<Correspondence> matches(source.size());
  const double c2 = o.inlier_distance_m * o.inlier_distance_m;
  double extent_m = 0;
  for (const auto& p : source) extent_m = std::max(extent_m, static_cast<double>(p.norm()));
  Eigen::Isometry3d searched_at = result.target_from_source;
  for (int it = 0; it < o.max_iterations; ++it) {
    const bool search = it == 0 || !NearSearch(result.target_from_source, searched_at, extent_m, o);
    if (search) searched_at = result.target_from_source;
    Match(source, target, result.target_from_source, o, search, &matches);
    // The update is a left perturbation T ← Exp(δ) T, δ = (δt, δθ): a point q
    // moves to q + δt + δθ × q, so ∂r/∂δt = n and ∂r/∂δθ = q × n.
    Matrix6 h = Matrix6::Zero();
    Vector6 g = Vector6::Zero();
    size_t used = 0;
    for (const Correspondence& c : matches) {  // in point order: the same sums on any thread count
      if (!c.found || std::abs(c.residual_m) > o.max_residual_m) continue;
      Vector6 j;
      j.head<3>() = c.normal;
      j.tail<3>() = c.point.cross(c.normal);
      const double w = 1.0 / (1.0 + c.residual_m * c.residual_m / c2);
      h.noalias() += w * j * j.transpose();
      g.noalias() += w * j * c.residual_m;
      ++used;
    }
    result.iterations = it + 1;
    if (used < 6) break;
    const Vector6 delta = h.ldlt().solve(-g);
    if (!delta.allFinite()) break;
    Eigen::Isometry3d step = Eigen::Isometry3d::Identity();
    step.linear() = ExpSO3(delta.tail<3>());
    step.translation() = delta.head<3>();
    result.target_from_source = step * result.target_from_source;
    if (delta.head<3>().norm() < o.converge_translation_m && delta.tail<3>().norm() < o.converge_rotation_rad) {
      result.converged = true;
      break;
    }
  }
  // The quality at the final pose.
  Match(source, target, result.target_from_source, o,
        !NearSearch(result.target_from_source, searched_at, extent_m, o), &matches);
  Eigen::Matrix3d normals = Eigen::Matrix3d::Zero();
  double sum_sq = 0;
  for (const Correspondence& c : matches) {
    if (!c.found || std::abs(c.residual_m) > o.inlier_distance_m) continue;
    ++result.num_inliers;
    sum_sq += c.residual_m * c.residual_m;
    normals += c.normal * c.normal.transpose();
  }
  if (result.num_inliers > 0) {
    const double n = static_cast<double>(result.num_inliers);
    result.inlier_fraction = n / static_cast<double>(source.size());
    result.rms_m = std::sqrt(sum_sq / n);
    result.min_constraint = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(normals / n).eigenvalues()(0);
  }
  return result;
}

}  // namespace forestinv::odometry
