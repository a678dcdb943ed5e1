#include "forestinv/trees/stem_split.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <numeric>
#include <utility>

#include "forestinv/trees/slice_circles.hpp"

namespace forestinv::trees {

namespace {

// Each circle of a voting slice holds at least this share of the slice's points.
constexpr double kMinGroupShare = 0.1;
// Circles may overlap by this fraction of their summed radii (fit noise on arcs).
constexpr double kMaxOverlapShare = 0.25;
// Largest lean a stem's circle centre may follow between slices (horizontal m per
// vertical m, ~17°) plus its radius: a vote off that track is a different object.
constexpr double kMaxCentreDrift = 0.3;
// Parts are tested again this many times (a stem the first test missed).
constexpr int kMaxDepth = 1;

struct Vote {
  double z_m = 0;  // mean world height of the slice
  size_t num_points = 0;
  std::vector<SliceCircle> circles;  // 2..split_max_stems
};

struct SliceTest {
  std::vector<Vote> votes;
  int tested = 0;
};

// The smallest number of circles (≥ 2) that explains the slice far better than
// one, or an empty vote.
Vote TestSlice(const std::vector<Eigen::Vector2d>& slice, const config::ClusterOptions& o) {
  const SliceCircle one = FitSliceCircle(slice);
  if (one.valid && one.rms_m <= o.split_min_rms_m) return {};
  const auto radius_ok = [&](double r) { return r >= o.split_min_radius_m && r <= o.split_max_radius_m; };
  for (int k = 2; k <= o.split_max_stems; ++k) {
    const SliceCircles fit = FitSliceCircles(slice, k);
    if (!fit.valid) continue;
    if (one.valid && !(fit.rms_m < o.split_max_rms_ratio * one.rms_m)) continue;
    bool ok = true;
    for (size_t a = 0; a < fit.circles.size() && ok; ++a) {
      const SliceCircle& ca = fit.circles[a];
      ok = radius_ok(ca.radius_m) && static_cast<double>(ca.num_points) >= kMinGroupShare * slice.size();
      for (size_t b = a + 1; b < fit.circles.size() && ok; ++b) {
        const SliceCircle& cb = fit.circles[b];
        ok = (ca.centre_m - cb.centre_m).norm() >= (1 - kMaxOverlapShare) * (ca.radius_m + cb.radius_m);
      }
    }
    if (!ok) continue;
    Vote v;
    v.num_points = slice.size();
    v.circles = fit.circles;
    return v;
  }
  return {};
}

SliceTest TestSlices(const std::vector<Eigen::Vector3d>& xyz, const std::vector<double>& height_m,
                     const std::vector<uint32_t>& indices, const config::ClusterOptions& o) {
  SliceTest out;
  double h_min = height_m[indices[0]], h_max = h_min;
  for (uint32_t i : indices) {
    h_min = std::min(h_min, height_m[i]);
    h_max = std::max(h_max, height_m[i]);
  }
  const double half = o.split_slice_thickness_m / 2;
  std::vector<Eigen::Vector2d> slice;
  for (double h = h_min + half; h <= h_max - half + 1e-9; h += o.split_slice_step_m) {
    slice.clear();
    double z_sum = 0;
    for (uint32_t i : indices) {
      if (std::abs(height_m[i] - h) > half) continue;
      // Relative to the cluster's first point: UTM-sized coordinates stay exact.
      slice.push_back((xyz[i] - xyz[indices[0]]).head<2>());
      z_sum += xyz[i].z();
    }
    if (slice.size() < static_cast<size_t>(o.split_min_slice_points)) continue;
    ++out.tested;
    Vote v = TestSlice(slice, o);
    if (v.circles.empty()) continue;
    v.z_m = z_sum / static_cast<double>(slice.size());
    out.votes.push_back(std::move(v));
  }
  return out;
}

// The votes for the most voted number of stems (ties: fewer), each with its
// circles in the order of the reference vote's (the one with most points), kept
// when every centre follows its reference centre within a leaning stem's drift.
std::vector<Vote> ConsistentVotes(const std::vector<Vote>& votes) {
  std::map<size_t, int> per_k;
  for (const Vote& v : votes) ++per_k[v.circles.size()];
  size_t k = 0;
  int most = 0;
  for (const auto& [kk, count] : per_k) {
    if (count > most) {
      most = count;
      k = kk;
    }
  }
  const Vote* ref = nullptr;
  for (const Vote& v : votes) {
    if (v.circles.size() == k && (!ref || v.num_points > ref->num_points)) ref = &v;
  }
  std::vector<Vote> out;
  for (const Vote& v : votes) {
    if (v.circles.size() != k) continue;
    // The pairing of circles to the reference's with the least total distance (k ≤ 4).
    std::vector<size_t> perm(k), best;
    std::iota(perm.begin(), perm.end(), size_t{0});
    double best_cost = std::numeric_limits<double>::infinity();
    do {
      double cost = 0;
      for (size_t c = 0; c < k; ++c) cost += (v.circles[perm[c]].centre_m - ref->circles[c].centre_m).norm();
      if (cost < best_cost) {
        best_cost = cost;
        best = perm;
      }
    } while (std::next_permutation(perm.begin(), perm.end()));
    Vote matched = v;
    bool ok = true;
    const double dz = std::abs(v.z_m - ref->z_m);
    for (size_t c = 0; c < k; ++c) {
      matched.circles[c] = v.circles[best[c]];
      const double drift = (matched.circles[c].centre_m - ref->circles[c].centre_m).norm();
      ok = ok && drift <= ref->circles[c].radius_m + kMaxCentreDrift * dz;
    }
    if (ok) out.push_back(std::move(matched));
  }
  return out;
}

// Least-squares line (x, y) = at0 + slope (z − z0) through a stem's circle centres.
struct StemTrack {
  Eigen::Vector2d at0 = Eigen::Vector2d::Zero();
  Eigen::Vector2d slope = Eigen::Vector2d::Zero();
  double z0 = 0;
  double radius_m = 0;  // median over the votes
  Eigen::Vector2d At(double z) const { return at0 + slope * (z - z0); }
};

StemTrack FitTrack(const std::vector<Vote>& votes, size_t c) {
  StemTrack t;
  for (const Vote& v : votes) {
    t.z0 += v.z_m;
    t.at0 += v.circles[c].centre_m;
  }
  t.z0 /= static_cast<double>(votes.size());
  t.at0 /= static_cast<double>(votes.size());
  double szz = 0;
  Eigen::Vector2d szc = Eigen::Vector2d::Zero();
  std::vector<double> radii;
  for (const Vote& v : votes) {
    const double dz = v.z_m - t.z0;
    szz += dz * dz;
    szc += dz * (v.circles[c].centre_m - t.at0);
    radii.push_back(v.circles[c].radius_m);
  }
  if (szz > 1e-6) t.slope = szc / szz;
  std::nth_element(radii.begin(), radii.begin() + radii.size() / 2, radii.end());
  t.radius_m = radii[radii.size() / 2];
  return t;
}

void Split(const std::vector<Eigen::Vector3d>& xyz, const std::vector<double>& height_m,
           const std::vector<uint32_t>& indices, const config::ClusterOptions& o, int depth, StemSplit* out) {
  const SliceTest test = TestSlices(xyz, height_m, indices, o);
  if (depth == 0) {
    out->tested_slices = test.tested;
    out->votes = static_cast<int>(test.votes.size());
  }
  const auto enough = [&](size_t votes) {
    return votes >= static_cast<size_t>(o.split_min_votes) && 2 * votes >= static_cast<size_t>(test.tested);
  };
  std::vector<Vote> votes;
  if (enough(test.votes.size())) votes = ConsistentVotes(test.votes);
  if (votes.size() < static_cast<size_t>(o.split_min_votes)) {
    out->parts.push_back(indices);
    return;
  }
  const size_t k = votes[0].circles.size();
  std::vector<StemTrack> track;
  for (size_t c = 0; c < k; ++c) track.push_back(FitTrack(votes, c));
  std::vector<std::vector<uint32_t>> part(k);
  for (uint32_t i : indices) {
    const Eigen::Vector2d p = (xyz[i] - xyz[indices[0]]).head<2>();
    size_t best = 0;
    double best_e = std::numeric_limits<double>::infinity();
    for (size_t c = 0; c < k; ++c) {
      const double e = std::abs((p - track[c].At(xyz[i].z())).norm() - track[c].radius_m);
      if (e < best_e) {
        best_e = e;
        best = c;
      }
    }
    part[best].push_back(i);
  }
  for (const auto& p : part) {
    if (p.empty()) continue;
    if (depth < kMaxDepth) {
      Split(xyz, height_m, p, o, depth + 1, out);
    } else {
      out->parts.push_back(p);
    }
  }
}

}  // namespace

StemSplit SplitTouchingStems(const std::vector<Eigen::Vector3d>& xyz, const std::vector<double>& height_m,
                             const std::vector<uint32_t>& indices, const config::ClusterOptions& options) {
  StemSplit out;
  if (indices.empty()) return out;
  if (options.split_max_stems < 2) {
    out.parts.push_back(indices);
    return out;
  }
  Split(xyz, height_m, indices, options, 0, &out);
  return out;
}

}  // namespace forestinv::trees
