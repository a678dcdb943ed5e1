#include "forestinv/odometry/back_end.hpp"

#include <algorithm>
#include <cmath>

#include "forestinv/core/error.hpp"

namespace forestinv::odometry {

BackEndResult OptimiseKeyframes(const KeyframeClouds& keyframes, const config::OdometryOptions& o,
                                bool gravity, std::vector<Eigen::Isometry3d>* keyframe_poses,
                                const std::vector<GnssObservation>* gnss) {
  BackEndResult result;
  keyframe_poses->clear();
  for (size_t k = 0; k < keyframes.size(); ++k) keyframe_poses->push_back(keyframes.world_from_body(k));
  const bool use_gnss = gnss != nullptr && o.gnss && !gnss->empty();
  PoseGraphGnss graph_gnss;
  if (use_gnss && o.gnss_in_graph) {
    const GnssAlignment start = AlignToGnss(*gnss, *keyframe_poses, gravity, o);
    if (start.valid) {
      graph_gnss.observations = *gnss;
      for (auto& obs : graph_gnss.observations) obs.sigma_m *= o.gnss_graph_sigma_scale;
      graph_gnss.enu_from_map = start.enu_from_map;
      graph_gnss.levelled = gravity;
      graph_gnss.cauchy_scale = o.gnss_loss_sigmas * o.gnss_loss_sigmas;
      result.gnss_in_graph = true;
    }
  }
  if (o.loop_closure && keyframes.size() >= 3) result.loops = FindLoopClosures(keyframes, o);
  std::vector<PoseGraphEdge> edges;
  constexpr double kDeg = M_PI / 180.0;
  for (size_t k = 1; k < keyframes.size(); ++k) {
    PoseGraphEdge e;
    e.from = k - 1;
    e.to = k;
    e.from_T_to = keyframes.world_from_body(k - 1).inverse() * keyframes.world_from_body(k);
    // Odometry error accumulates like a random walk along the path: variance
    // proportional to the distance between the keyframes (with a floor, so a
    // keyframe taken for a turn on the spot is not a rigid link).
    const double root_distance = std::sqrt(std::max(0.1, e.from_T_to.translation().norm()));
    e.sigma_m = o.graph_odometry_sigma_m * root_distance;
    e.sigma_rad = o.graph_odometry_sigma_deg * kDeg * root_distance;
    edges.push_back(e);
  }
  for (const LoopClosure& loop : result.loops) {
    if (!loop.accepted) continue;
    PoseGraphEdge e;
    e.from = loop.earlier;
    e.to = loop.later;
    e.from_T_to = loop.earlier_from_later;
    e.sigma_m = o.graph_loop_sigma_m;
    e.sigma_rad = o.graph_loop_sigma_deg * kDeg;
    // Ceres' Cauchy loss takes the scale on the squared residual.
    e.cauchy_scale = o.graph_loop_loss_sigmas * o.graph_loop_loss_sigmas;
    edges.push_back(e);
    ++result.loops_closed;
  }
  if ((result.loops_closed > 0 || result.gnss_in_graph) && !edges.empty()) {
    result.graph = OptimisePoseGraph(*keyframe_poses, edges, gravity ? o.graph_gravity_sigma_deg * kDeg : 0.0,
                                     result.gnss_in_graph ? &graph_gnss : nullptr);
    for (size_t k = 0; k < keyframes.size(); ++k) {
      result.max_correction_m = std::max(
          result.max_correction_m, (result.graph.poses[k].translation() - (*keyframe_poses)[k].translation()).norm());
    }
    *keyframe_poses = result.graph.poses;
  }
  if (use_gnss) result.georeference = AlignToGnss(*gnss, *keyframe_poses, gravity, o);
  return result;
}

void CorrectTrajectoryAndMap(const std::vector<int64_t>& stamps, const std::vector<Eigen::Isometry3d>& odometry,
                             const std::vector<Eigen::Isometry3d>& optimised,
                             std::vector<io::StampedPose>* trajectory, PointCloud* map) {
  if (stamps.empty() || stamps.size() != odometry.size() || stamps.size() != optimised.size()) {
    throw Error("odometry: keyframe corrections need one stamp, odometry pose and optimised pose per keyframe");
  }
  std::vector<Eigen::Isometry3d> keyframe_correction(stamps.size());
  for (size_t k = 0; k < stamps.size(); ++k) keyframe_correction[k] = optimised[k] * odometry[k].inverse();
  std::vector<Eigen::Isometry3d> scan_correction(trajectory->size());
  for (size_t s = 0; s < trajectory->size(); ++s) {
    const int64_t t = (*trajectory)[s].stamp_ns;
    const size_t k = static_cast<size_t>(std::upper_bound(stamps.begin(), stamps.end(), t) - stamps.begin());
    if (k == 0) {
      scan_correction[s] = keyframe_correction.front();
    } else if (k == stamps.size()) {
      scan_correction[s] = keyframe_correction.back();
    } else {
      const double f = static_cast<double>(t - stamps[k - 1]) / static_cast<double>(stamps[k] - stamps[k - 1]);
      scan_correction[s] = io::InterpolatePose(keyframe_correction[k - 1], keyframe_correction[k], f);
    }
    (*trajectory)[s].world_from_body = scan_correction[s] * (*trajectory)[s].world_from_body;
  }
  if (map == nullptr || map->empty()) return;
  const std::vector<double>& scan = map->Field("scan_index");
  for (size_t i = 0; i < map->size(); ++i) {
    const auto s = static_cast<size_t>(scan[i]);
    if (s >= scan_correction.size()) throw Error("odometry: map point with scan index beyond the trajectory");
    map->xyz[i] = scan_correction[s] * map->xyz[i];
  }
}

}  // namespace forestinv::odometry
