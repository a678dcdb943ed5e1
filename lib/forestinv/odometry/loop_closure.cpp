#include "forestinv/odometry/loop_closure.hpp"

#include <fmt/format.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>

#include "forestinv/odometry/ikd_tree.hpp"
#include "forestinv/odometry/voxel_grid.hpp"

namespace forestinv::odometry {

namespace {

// Keyframes first..last placed in keyframe `frame`'s body frame with the
// odometry poses, voxelised.
std::vector<Eigen::Vector3f> Submap(const KeyframeClouds& keyframes, size_t frame, size_t first,
                                    size_t last, double voxel_m) {
  std::vector<Eigen::Vector3d> points;
  const Eigen::Isometry3d frame_from_world = keyframes.world_from_body(frame).inverse();
  for (size_t k = first; k <= last; ++k) {
    const Eigen::Isometry3d frame_from_k = frame_from_world * keyframes.world_from_body(k);
    for (const auto& p : keyframes.Points(k)) points.push_back(frame_from_k * p.cast<double>());
  }
  const std::vector<Eigen::Vector3d> centroids = VoxelCentroids(points, voxel_m);
  std::vector<Eigen::Vector3f> out(centroids.size());
  for (size_t i = 0; i < centroids.size(); ++i) out[i] = centroids[i].cast<float>();
  return out;
}

// The keyframes that make candidate `loop`'s target: the earlier keyframe and
// loop_target_keyframes each side, but none within half the time gap of the
// later keyframe, so the match is against what the earlier pass mapped only.
struct TargetRange {
  size_t frame = 0, first = 0, last = 0;
  bool operator==(const TargetRange& o) const { return frame == o.frame && first == o.first && last == o.last; }
};

TargetRange TargetOf(const KeyframeClouds& keyframes, const config::OdometryOptions& o,
                     const LoopClosure& loop) {
  const size_t n = keyframes.size();
  const size_t i = loop.later, j = loop.earlier;
  const int64_t gap_ns = static_cast<int64_t>(o.loop_min_time_gap_s * 1e9);
  const size_t wt = static_cast<size_t>(o.loop_target_keyframes);
  size_t last = std::min(n - 1, j + wt);
  while (last > j && keyframes.stamp_ns(i) - keyframes.stamp_ns(last) < gap_ns / 2) --last;
  return {j, j >= wt ? j - wt : 0, last};
}

void Verify(const KeyframeClouds& keyframes, const config::OdometryOptions& o, const IkdTree& target,
            LoopClosure* loop) {
  const size_t n = keyframes.size();
  const size_t i = loop->later, j = loop->earlier;
  const size_t ws = static_cast<size_t>(o.loop_source_keyframes);
  const double source_voxel_m = o.loop_source_voxel_m > 0 ? o.loop_source_voxel_m : 2.0 * o.loop_voxel_m;
  const std::vector<Eigen::Vector3f> source =
      Submap(keyframes, i, i >= ws ? i - ws : 0, std::min(n - 1, i + ws), source_voxel_m);

  PointToPlaneOptions icp;
  icp.max_iterations = o.loop_max_iterations;
  icp.plane_neighbours = o.plane_neighbours;
  icp.plane_max_neighbour_distance_m = o.plane_max_neighbour_distance_m;
  icp.plane_max_thickness_m = o.plane_max_thickness_m;
  icp.inlier_distance_m = o.loop_inlier_distance_m;
  icp.max_residual_m = std::max(o.loop_inlier_distance_m, 0.5 * o.loop_max_correction_m);
  const Eigen::Isometry3d guess = keyframes.world_from_body(j).inverse() * keyframes.world_from_body(i);
  loop->registration = RegisterPointToPlane(source, target, guess, icp);
  loop->earlier_from_later = loop->registration.target_from_source;
  loop->correction_m = (guess.inverse() * loop->earlier_from_later).translation().norm();
  const PointToPlaneResult& r = loop->registration;
  if (r.inlier_fraction < o.loop_min_inlier_fraction) {
    loop->verdict = fmt::format("inlier fraction {:.2f} < {:.2f}", r.inlier_fraction, o.loop_min_inlier_fraction);
  } else if (r.rms_m > o.loop_max_rms_m) {
    loop->verdict = fmt::format("rms {:.3f} m > {:.3f} m", r.rms_m, o.loop_max_rms_m);
  } else if (r.min_constraint < o.loop_min_constraint) {
    loop->verdict = fmt::format("ambiguous: weakest direction {:.3f} < {:.3f}", r.min_constraint, o.loop_min_constraint);
  } else if (loop->correction_m > o.loop_max_correction_m) {
    loop->verdict = fmt::format("correction {:.2f} m > {:.2f} m", loop->correction_m, o.loop_max_correction_m);
  } else {
    loop->accepted = true;
    loop->verdict = "accepted";
  }
}

}  // namespace

std::vector<LoopClosure> FindLoopClosures(const KeyframeClouds& keyframes,
                                          const config::OdometryOptions& o) {
  std::vector<LoopClosure> loops;
  const int64_t gap_ns = static_cast<int64_t>(o.loop_min_time_gap_s * 1e9);
  double path_since_candidate = 0;  // along the keyframes since the last candidate (m)
  for (size_t i = 0; i < keyframes.size(); ++i) {
    const Eigen::Vector3d p = keyframes.world_from_body(i).translation();
    if (i > 0) path_since_candidate += (p - keyframes.world_from_body(i - 1).translation()).norm();
    if (!loops.empty() && path_since_candidate < o.loop_candidate_spacing_m) continue;
    double best = o.loop_search_radius_m;
    size_t best_j = i;
    for (size_t j = 0; j < i; ++j) {
      if (keyframes.stamp_ns(i) - keyframes.stamp_ns(j) < gap_ns) break;  // stamps increase with j
      const double d = (keyframes.world_from_body(j).translation() - p).norm();
      if (d <= best) {  // ties go to the later keyframe: the one with less drift in between
        best = d;
        best_j = j;
      }
    }
    if (best_j == i) continue;
    LoopClosure loop;
    loop.earlier = best_j;
    loop.later = i;
    loop.guess_distance_m = best;
    loops.push_back(loop);
    path_since_candidate = 0;
  }
  // Consecutive keyframes of a pass often find the same earlier keyframe:
  // candidates with the same target submap share one tree (built once, ~half
  // the verification's time), and groups are verified in parallel, members too.
  std::vector<std::pair<TargetRange, std::vector<size_t>>> groups;
  for (size_t k = 0; k < loops.size(); ++k) {
    const TargetRange t = TargetOf(keyframes, o, loops[k]);
    if (groups.empty() || !(groups.back().first == t)) groups.push_back({t, {}});
    groups.back().second.push_back(k);
  }
  tbb::parallel_for(size_t{0}, groups.size(), [&](size_t g) {
    const TargetRange& t = groups[g].first;
    IkdTree target;
    target.Build(Submap(keyframes, t.frame, t.first, t.last, o.loop_voxel_m));
    const std::vector<size_t>& members = groups[g].second;
    tbb::parallel_for(size_t{0}, members.size(), [&](size_t m) { Verify(keyframes, o, target, &loops[members[m]]); });
  });
  return loops;
}

}  // namespace forestinv::odometry
