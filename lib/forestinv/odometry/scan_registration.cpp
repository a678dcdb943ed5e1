#include "forestinv/odometry/scan_registration.hpp"

#include <tbb/parallel_for.h>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <cmath>

#include "forestinv/odometry/so3.hpp"

namespace forestinv::odometry {

namespace {

using Row6 = Eigen::Matrix<double, 1, 6>;
using Matrix6 = Eigen::Matrix<double, 6, 6>;
using Vector6 = Eigen::Matrix<double, 6, 1>;

struct Match {
  bool found = false;  // a plane was found for the point
  Plane plane;
  bool ok = false;     // ...and its residual passes the gate
  Row6 jacobian = Row6::Zero();  // d r / d(δp, δθ)
  double residual_m = 0;
};

// The error-state index of pose component k (0–2 position, 3–5 rotation).
int PoseIndex(int k) { return k < 3 ? kPos + k : kRot + (k - 3); }

// Residual and Jacobian of point i against its plane at state x.
void Linearise(const Eigen::Vector3d& p, const NavState& x, double max_residual_m, Match* m) {
  m->ok = false;
  if (!m->found) return;
  const Eigen::Vector3d q = x.world_from_body * p + x.position_m;
  const double res = m->plane.normal.dot(q) + m->plane.offset;
  if (std::abs(res) > max_residual_m) return;
  m->ok = true;
  m->residual_m = res;
  m->jacobian.head<3>() = m->plane.normal.transpose();
  // q(δθ) = R·Exp(δθ)·p + t ≈ R p − R [p]× δθ.
  m->jacobian.tail<3>() = -m->plane.normal.transpose() * x.world_from_body * Skew(p);
}

// Finds each point's plane among its nearest map points (search = true), or
// keeps the planes found before and only re-linearises.
template <class Map>
void MatchPoints(const std::vector<Eigen::Vector3d>& points_body, const Map& map,
                 const config::OdometryOptions& o, const NavState& x, bool search, std::vector<Match>* matches,
                 MapNeighbours* nearest) {
  const size_t k = static_cast<size_t>(o.plane_neighbours);
  const float reach = static_cast<float>(o.plane_max_neighbour_distance_m);
  tbb::parallel_for(tbb::blocked_range<size_t>(0, points_body.size(), 256), [&](const tbb::blocked_range<size_t>& r) {
    // The block's searches run interleaved (IkdTree::KNearestInterleaved).
    // Kept per thread: each query's neighbour list keeps its room from block
    // to block (else three allocations a query, ~30k a scan).
    thread_local std::vector<Eigen::Vector3f> queries;
    thread_local std::vector<std::vector<IkdNeighbour>> found;
    if (search) {
      queries.clear();
      for (size_t i = r.begin(); i != r.end(); ++i) {
        queries.push_back((x.world_from_body * points_body[i] + x.position_m).cast<float>());
      }
      map.KNearestBatch(queries, static_cast<int>(k), &found, reach);
    }
    for (size_t i = r.begin(); i != r.end(); ++i) {
      Match& m = (*matches)[i];
      const Eigen::Vector3d& p = points_body[i];
      if (search) {
        const std::vector<IkdNeighbour>& neighbours = found[i - r.begin()];
        m.found = neighbours.size() == k && FitPlane(neighbours, &m.plane) &&
                  m.plane.thickness_m <= o.plane_max_thickness_m && m.plane.spread >= o.plane_min_spread;
        if (nearest != nullptr) {
          nearest->count[i] = static_cast<uint8_t>(neighbours.size());
          for (size_t j = 0; j < neighbours.size(); ++j) nearest->points[i * k + j] = neighbours[j].point;
        }
      }
      Linearise(p, x, o.max_residual_m, &m);
    }
  });
}

// Planes are found again once the estimate has moved this far from where they
// were last found: nearer, a point's nearest map points stay the same ones.
constexpr double kResearchTranslationM = 0.01;
constexpr double kResearchRotationRad = 0.1 * M_PI / 180.0;

// The eigenvalues l0 <= l1 <= l2 of a scatter matrix (symmetric, positive
// semi-definite) and the eigenvector of l0, for a plane fit: l0 by Newton's
// method on the characteristic polynomial from 0 (left of its smallest root,
// where the cubic rises and is concave, so every step stays left of l0 and
// the iteration cannot overshoot), l1 and l2 from the polynomial's other
// coefficients, the vector as the widest cross product of two rows of
// S - l0 I. Eigen's closed-form solver spent much of its time in atan2, sin
// and cos and computed all three vectors: this takes ~0.6 of its time
// (perf, the 20k-point survey: 4.5 -> 2.7 % of the stage). False when l0
// does not settle (near a double root, where Newton slows down), and the
// caller asks Eigen.
bool SmallestEigenpair(const Eigen::Matrix3d& s, Eigen::Vector3d* normal, double* l1, double* l2) {
  const double c2 = s.trace();
  const double c1 = s(0, 0) * s(1, 1) - s(0, 1) * s(0, 1) + s(0, 0) * s(2, 2) - s(0, 2) * s(0, 2) +
                    s(1, 1) * s(2, 2) - s(1, 2) * s(1, 2);
  const double c0 = s.determinant();
  if (!(c2 > 0) || !(c1 > 0)) return false;  // rank 0 or 1: no plane
  // det(λI − S) = λ³ − c2 λ² + c1 λ − c0.
  double l0 = 0;
  bool settled = false;
  for (int it = 0; it < 40; ++it) {
    const double f = ((l0 - c2) * l0 + c1) * l0 - c0;
    const double df = (3 * l0 - 2 * c2) * l0 + c1;
    if (!(df > 0)) break;
    const double step = -f / df;
    if (!(step > 1e-15 * c2)) {
      settled = true;
      break;
    }
    l0 += step;
  }
  if (!settled) return false;
  // l1 + l2 = c2 − l0 and l1 l2 = c1 − l0 (l1 + l2).
  const double sum = c2 - l0, product = std::max(0.0, c1 - l0 * sum);
  *l2 = 0.5 * (sum + std::sqrt(std::max(0.0, sum * sum - 4 * product)));
  *l1 = *l2 > 0 ? product / *l2 : 0.0;
  Eigen::Matrix3d m = s;
  m.diagonal().array() -= l0;
  const Eigen::Vector3d c01 = m.row(0).cross(m.row(1)), c02 = m.row(0).cross(m.row(2)),
                        c12 = m.row(1).cross(m.row(2));
  const double n01 = c01.squaredNorm(), n02 = c02.squaredNorm(), n12 = c12.squaredNorm();
  const Eigen::Vector3d& widest = n01 >= n02 && n01 >= n12 ? c01 : n02 >= n12 ? c02 : c12;
  const double n2 = std::max(n01, std::max(n02, n12));
  if (!(n2 > 0)) return false;
  *normal = widest / std::sqrt(n2);
  return true;
}

}  // namespace

bool FitPlane(const std::vector<IkdNeighbour>& points, Plane* plane) {
  if (points.size() < 3) return false;
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  for (const auto& p : points) centroid += p.point.cast<double>();
  centroid /= static_cast<double>(points.size());
  Eigen::Matrix3d scatter = Eigen::Matrix3d::Zero();
  for (const auto& p : points) {
    const Eigen::Vector3d d = p.point.cast<double>() - centroid;
    scatter += d * d.transpose();
  }
  double l1 = 0, l2 = 0;
  if (!SmallestEigenpair(scatter, &plane->normal, &l1, &l2)) {
    // The closed-form 3×3 solver: exact enough for a normal whose plane passed the thickness check.
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig;
    eig.computeDirect(scatter);
    plane->normal = eig.eigenvectors().col(0);
    l1 = eig.eigenvalues()(1);
    l2 = eig.eigenvalues()(2);
  }
  // Collinear points (second eigenvalue ~ 0) leave the normal's direction free.
  if (!(l1 > 1e-10 * std::max(1.0, l2))) return false;
  plane->offset = -plane->normal.dot(centroid);
  plane->thickness_m = 0;
  plane->spread = std::sqrt(std::max(0.0, l1) / l2);
  for (const auto& p : points) {
    plane->thickness_m = std::max(plane->thickness_m, std::abs(plane->normal.dot(p.point.cast<double>()) + plane->offset));
  }
  return true;
}

namespace {

// RegisterScan on either kind of map.
template <class Map>
RegistrationResult Register(const std::vector<Eigen::Vector3d>& points_body, const Map& map,
                            const config::OdometryOptions& o, NavState* state, Covariance15* covariance,
                            MapNeighbours* nearest) {
  RegistrationResult result;
  if (nearest != nullptr) {
    nearest->k = static_cast<size_t>(std::max(0, o.plane_neighbours));
    nearest->points.resize(points_body.size() * nearest->k);
    nearest->count.assign(points_body.size(), 0);
  }
  result.num_points = points_body.size();
  const NavState prior = *state;
  const Covariance15 prior_information = covariance->inverse();
  const double weight = 1.0 / (o.point_noise_m * o.point_noise_m);
  const double rotation_tol_rad = o.converge_rotation_deg * M_PI / 180.0;
  std::vector<Match> matches(points_body.size());
  Covariance15 information = prior_information;
  bool have_update = false;
  NavState searched_at = *state;
  for (int it = 0; it < o.max_iterations; ++it) {
    const ErrorVector15 moved = BoxMinus(*state, searched_at);
    const bool search = it == 0 || moved.segment<3>(kPos).norm() > kResearchTranslationM ||
                        moved.segment<3>(kRot).norm() > kResearchRotationRad;
    if (search) searched_at = *state;
    MatchPoints(points_body, map, o, *state, search, &matches, nearest);
    Matrix6 hth = Matrix6::Zero();
    Vector6 htr = Vector6::Zero();
    size_t inliers = 0;
    double sum_sq = 0;
    for (const Match& m : matches) {  // in point order: the same sums on any thread count
      if (!m.ok) continue;
      hth.noalias() += m.jacobian.transpose() * m.jacobian;
      htr.noalias() += m.jacobian.transpose() * m.residual_m;
      sum_sq += m.residual_m * m.residual_m;
      ++inliers;
    }
    result.iterations = it + 1;
    result.num_inliers = inliers;
    result.rms_residual_m = inliers > 0 ? std::sqrt(sum_sq / static_cast<double>(inliers)) : 0.0;
    // Six unknowns need six constraints; with fewer, keep the IMU prediction.
    if (inliers < 6) break;
    const Eigen::SelfAdjointEigenSolver<Matrix6> eig(hth * weight);
    result.degeneracy = eig.eigenvalues()(0);
    result.degenerate_direction = eig.eigenvectors().col(0);
    information = prior_information;
    ErrorVector15 rhs = -prior_information * BoxMinus(*state, prior);
    for (int a = 0; a < 6; ++a) {
      rhs(PoseIndex(a)) -= weight * htr(a);
      for (int b = 0; b < 6; ++b) information(PoseIndex(a), PoseIndex(b)) += weight * hth(a, b);
    }
    const ErrorVector15 delta = information.ldlt().solve(rhs);
    *state = BoxPlus(*state, delta);
    have_update = true;
    if (delta.segment<3>(kPos).norm() < o.converge_translation_m &&
        delta.segment<3>(kRot).norm() < rotation_tol_rad) {
      result.converged = true;
      break;
    }
  }
  if (have_update) {
    const Covariance15 posterior = information.inverse();
    *covariance = 0.5 * (posterior + posterior.transpose());
  }
  return result;
}

}  // namespace

RegistrationResult RegisterScan(const std::vector<Eigen::Vector3d>& points_body, const IkdTree& map,
                                const config::OdometryOptions& options, NavState* state, Covariance15* covariance,
                                MapNeighbours* nearest) {
  return Register(points_body, map, options, state, covariance, nearest);
}

RegistrationResult RegisterScan(const std::vector<Eigen::Vector3d>& points_body, const TiledMap& map,
                                const config::OdometryOptions& options, NavState* state, Covariance15* covariance,
                                MapNeighbours* nearest) {
  return Register(points_body, map, options, state, covariance, nearest);
}

}  // namespace forestinv::odometry
