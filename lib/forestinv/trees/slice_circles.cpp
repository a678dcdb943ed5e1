#include "forestinv/trees/slice_circles.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>

namespace forestinv::trees {

namespace {

constexpr int kGaussNewtonSteps = 5;
constexpr int kMaxRounds = 20;

double Rms(const std::vector<Eigen::Vector2d>& points, const std::vector<uint32_t>& idx,
           const Eigen::Vector2d& c, double r) {
  double sum = 0;
  for (uint32_t i : idx) {
    const double e = (points[i] - c).norm() - r;
    sum += e * e;
  }
  return std::sqrt(sum / static_cast<double>(idx.size()));
}

std::vector<uint32_t> AllIndices(size_t n) {
  std::vector<uint32_t> idx(n);
  for (size_t i = 0; i < n; ++i) idx[i] = static_cast<uint32_t>(i);
  return idx;
}

}  // namespace

SliceCircle FitSliceCircle(const std::vector<Eigen::Vector2d>& points, const std::vector<uint32_t>* subset) {
  const std::vector<uint32_t> all = subset ? std::vector<uint32_t>() : AllIndices(points.size());
  const std::vector<uint32_t>& idx = subset ? *subset : all;
  SliceCircle out;
  out.num_points = idx.size();
  if (idx.size() < 3) return out;
  // Centred coordinates keep the normal equations well conditioned.
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  for (uint32_t i : idx) mean += points[i];
  mean /= static_cast<double>(idx.size());
  Eigen::Matrix3d ata = Eigen::Matrix3d::Zero();
  Eigen::Vector3d atb = Eigen::Vector3d::Zero();
  for (uint32_t i : idx) {
    const Eigen::Vector2d p = points[i] - mean;
    const Eigen::Vector3d a(p.x(), p.y(), 1.0);
    ata += a * a.transpose();
    atb += a * (-p.squaredNorm());
  }
  const Eigen::FullPivLU<Eigen::Matrix3d> lu(ata);
  if (lu.rank() < 3) return out;  // collinear: no circle
  const Eigen::Vector3d def = lu.solve(atb);
  Eigen::Vector2d c(-def(0) / 2, -def(1) / 2);
  const double r2 = c.squaredNorm() - def(2);
  if (!(r2 > 0) || !std::isfinite(r2)) return out;
  double r = std::sqrt(r2);

  // Gauss–Newton on e_i = ‖p_i − c‖ − r; a step is kept only if it lowers the cost.
  double cost = Rms(points, idx, c + mean, r);
  for (int step = 0; step < kGaussNewtonSteps; ++step) {
    Eigen::Matrix3d jtj = Eigen::Matrix3d::Zero();
    Eigen::Vector3d jte = Eigen::Vector3d::Zero();
    for (uint32_t i : idx) {
      const Eigen::Vector2d d = points[i] - mean - c;
      const double dn = d.norm();
      if (dn < 1e-12) continue;
      const Eigen::Vector3d j(-d.x() / dn, -d.y() / dn, -1.0);
      jtj += j * j.transpose();
      jte += j * (dn - r);
    }
    const Eigen::Vector3d delta = jtj.ldlt().solve(-jte);
    if (!delta.allFinite()) break;
    const Eigen::Vector2d c_new = c + delta.head<2>();
    const double r_new = r + delta(2);
    if (!(r_new > 0)) break;
    const double cost_new = Rms(points, idx, c_new + mean, r_new);
    if (!(cost_new < cost)) break;
    c = c_new;
    r = r_new;
    cost = cost_new;
  }
  out.valid = true;
  out.centre_m = c + mean;
  out.radius_m = r;
  out.rms_m = cost;
  return out;
}

SliceCircles FitSliceCircles(const std::vector<Eigen::Vector2d>& points, int k) {
  SliceCircles out;
  const size_t n = points.size();
  out.member.assign(n, 0);
  if (k < 1 || k > 8 || n < 3 * static_cast<size_t>(k)) return out;
  const size_t kk = static_cast<size_t>(k);
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  for (const auto& p : points) mean += p;
  mean /= static_cast<double>(n);

  // Farthest-point seeds: each seed is the point least explained by the previous ones.
  std::vector<Eigen::Vector2d> seed;
  std::vector<double> d2(n);
  for (size_t i = 0; i < n; ++i) d2[i] = (points[i] - mean).squaredNorm();
  while (seed.size() < kk) {
    const size_t far = static_cast<size_t>(std::max_element(d2.begin(), d2.end()) - d2.begin());
    seed.push_back(points[far]);
    for (size_t i = 0; i < n; ++i) {
      d2[i] = seed.size() == 1 ? (points[i] - seed[0]).squaredNorm()
                               : std::min(d2[i], (points[i] - seed.back()).squaredNorm());
    }
  }

  // k-means: a first partition into compact groups.
  for (int round = 0; round < kMaxRounds; ++round) {
    bool moved = false;
    std::vector<Eigen::Vector2d> sum(kk, Eigen::Vector2d::Zero());
    std::vector<size_t> count(kk, 0);
    for (size_t i = 0; i < n; ++i) {
      uint8_t best = 0;
      for (size_t c = 1; c < kk; ++c) {
        if ((points[i] - seed[c]).squaredNorm() < (points[i] - seed[best]).squaredNorm()) best = uint8_t(c);
      }
      moved = moved || best != out.member[i];
      out.member[i] = best;
      sum[best] += points[i];
      ++count[best];
    }
    for (size_t c = 0; c < kk; ++c) {
      if (count[c] == 0) return out;
      seed[c] = sum[c] / static_cast<double>(count[c]);
    }
    if (!moved && round > 0) break;
  }

  // Rim assignment: the groups become the circles that explain the slice.
  const auto fit_groups = [&]() {
    std::vector<std::vector<uint32_t>> group(kk);
    for (size_t i = 0; i < n; ++i) group[out.member[i]].push_back(static_cast<uint32_t>(i));
    out.circles.assign(kk, SliceCircle());
    bool ok = true;
    for (size_t c = 0; c < kk; ++c) {
      out.circles[c] = FitSliceCircle(points, &group[c]);
      ok = ok && out.circles[c].valid;
    }
    return ok;
  };
  for (int round = 0; round < kMaxRounds; ++round) {
    if (!fit_groups()) return out;
    bool moved = false;
    for (size_t i = 0; i < n; ++i) {
      uint8_t best = 0;
      double best_e = std::numeric_limits<double>::infinity();
      for (size_t c = 0; c < kk; ++c) {
        const double e = std::abs((points[i] - out.circles[c].centre_m).norm() - out.circles[c].radius_m);
        if (e < best_e) {
          best_e = e;
          best = uint8_t(c);
        }
      }
      moved = moved || best != out.member[i];
      out.member[i] = best;
    }
    if (!moved) break;
  }
  if (!fit_groups()) return out;
  double sse = 0;
  for (const SliceCircle& c : out.circles) sse += c.rms_m * c.rms_m * static_cast<double>(c.num_points);
  out.rms_m = std::sqrt(sse / static_cast<double>(n));
  out.valid = true;
  return out;
}

}  // namespace forestinv::trees
