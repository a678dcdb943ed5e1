#include "forestinv/trees/stem_clusters.hpp"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <string>
#include <tuple>

#include "forestinv/core/error.hpp"
#include "forestinv/core/semantic_class.hpp"
#include "forestinv/trees/cluster_axis.hpp"
#include "forestinv/trees/dbscan.hpp"
#include "forestinv/trees/stem_merge.hpp"
#include "forestinv/trees/stem_split.hpp"

namespace forestinv::trees {

namespace {

// A stem whose axis is flatter than this (|direction.z|) is not carried down to
// the ground: extrapolating a near-horizontal line would throw the base far away.
constexpr double kMinAxisZForBase = 0.5;
// Section circles outside this radius range are not stems; the centroid places those.
constexpr double kMinSectionRadiusM = 0.02;
constexpr double kMaxSectionRadiusM = 0.6;

std::vector<uint32_t> BandPoints(const PointCloud& map, const config::ClusterOptions& o) {
  const auto& label = map.Field("label");
  const auto& height = map.Field("height_m");
  const double trunk = static_cast<double>(SemanticClass::kTrunk);
  std::vector<uint32_t> band;
  for (size_t i = 0; i < map.size(); ++i) {
    // NaN heights (outside the DEM) fail both comparisons and stay out.
    if (label[i] == trunk && height[i] >= o.band_min_height_m && height[i] <= o.band_max_height_m) {
      band.push_back(static_cast<uint32_t>(i));
    }
  }
  return band;
}

void Describe(const PointCloud& map, const std::vector<double>& height, const config::ClusterOptions& o,
              StemCluster* s) {
  const AxisLine axis = FitAxisLine(map.xyz, s->point_indices);
  s->axis_direction = axis.direction;
  s->num_points = s->point_indices.size();
  s->min_height_m = s->max_height_m = height[s->point_indices[0]];
  for (uint32_t i : s->point_indices) {
    s->min_height_m = std::min(s->min_height_m, height[i]);
    s->max_height_m = std::max(s->max_height_m, height[i]);
  }
  std::vector<uint32_t> base;
  double ground_sum = 0;
  for (uint32_t i : s->point_indices) {
    if (height[i] > s->min_height_m + o.base_slice_m) continue;
    base.push_back(i);
    ground_sum += map.xyz[i].z() - height[i];
  }
  const double ground_z = ground_sum / static_cast<double>(base.size());
  const Eigen::Vector3d& d = axis.direction;
  // The section centre of the lowest part, across the whole stem's axis.
  const Eigen::Vector3d centre = SectionCentre(map.xyz, base, d, kMinSectionRadiusM, kMaxSectionRadiusM);
  s->base_xyz_m = d.z() >= kMinAxisZForBase ? Eigen::Vector3d(centre + d * ((ground_z - centre.z()) / d.z()))
                                            : Eigen::Vector3d(centre.x(), centre.y(), ground_z);
}

// Stems side by side that are arcs of one circle (stem_merge.hpp) joined, pairs
// tested in parallel and joined in index order (the smaller index keeps them).
std::vector<StemCluster> JoinArcsOfOneStem(const PointCloud& map, const std::vector<double>& height,
                                           const config::ClusterOptions& options, std::vector<StemCluster> stems,
                                           size_t* merges) {
  const size_t n = stems.size();
  const double reach = 2 * options.split_max_radius_m;
  std::vector<std::vector<uint32_t>> partners(n);
  tbb::parallel_for(size_t{0}, n, [&](size_t i) {
    for (size_t j = i + 1; j < n; ++j) {
      if ((stems[i].base_xyz_m.head<2>() - stems[j].base_xyz_m.head<2>()).norm() > reach) continue;
      if (ArcsOfOneStem(map.xyz, height, stems[i].point_indices, stems[j].point_indices, options)) {
        partners[i].push_back(static_cast<uint32_t>(j));
      }
    }
  });
  std::vector<uint32_t> root(n);
  std::iota(root.begin(), root.end(), 0u);
  const auto find = [&](uint32_t x) {
    while (root[x] != x) x = root[x] = root[root[x]];
    return x;
  };
  for (size_t i = 0; i < n; ++i) {
    for (uint32_t j : partners[i]) {
      uint32_t ri = find(static_cast<uint32_t>(i)), rj = find(j);
      if (ri == rj) continue;
      if (ri > rj) std::swap(ri, rj);
      root[rj] = ri;
    }
  }
  std::vector<StemCluster> joined;
  std::vector<size_t> slot(n, SIZE_MAX);
  for (size_t i = 0; i < n; ++i) {
    const uint32_t r = find(static_cast<uint32_t>(i));
    if (slot[r] == SIZE_MAX) {
      slot[r] = joined.size();
      joined.push_back(std::move(stems[i]));
      continue;
    }
    auto& dst = joined[slot[r]].point_indices;
    dst.insert(dst.end(), stems[i].point_indices.begin(), stems[i].point_indices.end());
    joined[slot[r]].num_points = 0;  // marks it for describing again
    ++*merges;
  }
  tbb::parallel_for(size_t{0}, joined.size(), [&](size_t s) {
    if (joined[s].num_points != 0) return;
    std::sort(joined[s].point_indices.begin(), joined[s].point_indices.end());
    Describe(map, height, options, &joined[s]);
  });
  return joined;
}

}  // namespace

StemClusterResult ClusterStems(const PointCloud& map, const config::ClusterOptions& options) {
  std::string why;
  if (!options.Check(&why)) throw Error("cluster." + why);
  for (const char* field : {"label", "height_m"}) {
    if (!map.HasField(field)) throw Error(std::string("cluster: the map has no \"") + field + "\" field");
  }
  if (map.size() >= UINT32_MAX) throw Error("cluster: the map has too many points for 32-bit indices");
  const std::vector<double>& height = map.Field("height_m");
  StemClusterResult out;
  out.point_tree_id.assign(map.size(), -1);

  // 1–2. Band and DBSCAN.
  const std::vector<uint32_t> band = BandPoints(map, options);
  out.stats.band_points = band.size();
  std::vector<Eigen::Vector3d> band_xyz(band.size());
  for (size_t k = 0; k < band.size(); ++k) band_xyz[k] = map.xyz[band[k]];
  const DbscanResult db = Dbscan(band_xyz, options.eps_m, options.min_points);
  out.stats.noise_points = db.num_noise;
  out.stats.clusters_found = static_cast<size_t>(db.num_clusters);
  std::vector<std::vector<uint32_t>> clusters(static_cast<size_t>(db.num_clusters));
  for (size_t k = 0; k < band.size(); ++k) {
    if (db.labels[k] != DbscanResult::kNoise) clusters[static_cast<size_t>(db.labels[k])].push_back(band[k]);
  }

  // 3. Splits, per cluster in parallel; pieces keep cluster order, then part order.
  std::vector<StemSplit> splits(clusters.size());
  tbb::parallel_for(size_t{0}, clusters.size(),
                    [&](size_t c) { splits[c] = SplitTouchingStems(map.xyz, height, clusters[c], options); });
  std::vector<std::vector<uint32_t>> pieces;
  for (auto& s : splits) {
    out.stats.splits += s.parts.size() - 1;
    for (auto& p : s.parts) pieces.push_back(std::move(p));
  }

  // 4. Merges.
  std::vector<AxisLine> axes(pieces.size());
  tbb::parallel_for(size_t{0}, pieces.size(), [&](size_t p) { axes[p] = FitAxisLine(map.xyz, pieces[p]); });
  const std::vector<uint32_t> stem_of_piece = MergeStemPieces(axes, options);
  const size_t num_stems =
      stem_of_piece.empty() ? 0 : *std::max_element(stem_of_piece.begin(), stem_of_piece.end()) + 1;
  out.stats.merges = pieces.size() - num_stems;
  std::vector<StemCluster> stems(num_stems);
  for (size_t p = 0; p < pieces.size(); ++p) {
    auto& dst = stems[stem_of_piece[p]].point_indices;
    dst.insert(dst.end(), pieces[p].begin(), pieces[p].end());
  }
  tbb::parallel_for(size_t{0}, stems.size(), [&](size_t s) {
    std::sort(stems[s].point_indices.begin(), stems[s].point_indices.end());
    Describe(map, height, options, &stems[s]);
  });
  stems = JoinArcsOfOneStem(map, height, options, std::move(stems), &out.stats.merges);

  // 5. The paper's base-height rule, then the span and size rules.
  for (auto& s : stems) {
    if (s.min_height_m > options.max_base_height_m) {
      ++out.stats.discarded_high;
    } else if (s.max_height_m - s.min_height_m < options.min_height_span_m) {
      ++out.stats.discarded_short;
    } else if (s.num_points < static_cast<size_t>(options.min_cluster_points)) {
      ++out.stats.discarded_small;
    } else {
      out.stems.push_back(std::move(s));
    }
  }

  // 6. Ids by position.
  std::sort(out.stems.begin(), out.stems.end(), [](const StemCluster& a, const StemCluster& b) {
    return std::make_tuple(a.base_xyz_m.x(), a.base_xyz_m.y(), a.point_indices[0]) <
           std::make_tuple(b.base_xyz_m.x(), b.base_xyz_m.y(), b.point_indices[0]);
  });
  for (size_t k = 0; k < out.stems.size(); ++k) {
    out.stems[k].tree_id = static_cast<int32_t>(k + 1);
    for (uint32_t i : out.stems[k].point_indices) out.point_tree_id[i] = out.stems[k].tree_id;
  }
  out.stats.stems = out.stems.size();
  return out;
}

}  // namespace forestinv::trees
