#pragma once
// DBSCAN (Ester et al. 1996) over 3-D points, as the paper clusters trunk
// points (it accelerates the ε queries with a k-d tree; a uniform grid does the
// same job here, with the grid-DBSCAN shortcuts of Gunawan 2013).
//
// Definitions: N(p) = points within eps_m of p, p included. p is a core point
// when |N(p)| ≥ min_points. Core points within eps_m of each other are in the
// same cluster (the transitive closure is the cluster's core). A non-core point
// with a core point in N(p) is a border point; any cluster owning one of those
// core points may claim it. Rule used here, so the answer is unique: a border
// point joins the cluster of its nearest core neighbour, ties going to the
// smaller point index. Other points are noise.
//
// The grid's cells are eps_m/√3 wide, so any two points of one cell are within
// eps_m: a cell with min_points points is all core, the core points of a cell
// are one cluster, and two neighbouring cells need one close core pair to be
// joined — found once, not for every point.
//
// Deterministic for any thread count: core flags and border choices are per
// point; the core partition is a set of connected components, found with a
// concurrent union-find that always links the larger root under the smaller one
// (so a root is its component's smallest index, whatever the order of unions).
// Clusters are numbered 0, 1, ... in the order of their smallest core point index.
#include <Eigen/Core>
#include <cstdint>
#include <vector>

namespace forestinv::trees {

struct DbscanResult {
  static constexpr int32_t kNoise = -1;
  std::vector<int32_t> labels;  // per point: cluster 0..num_clusters-1, or kNoise
  std::vector<uint8_t> core;    // per point: 1 for core points
  int32_t num_clusters = 0;
  size_t num_core = 0, num_border = 0, num_noise = 0;
};

// Throws Error when eps_m is not > 0 or min_points < 1 (or as SpatialGrid does).
DbscanResult Dbscan(const std::vector<Eigen::Vector3d>& points, double eps_m, int min_points);

}  // namespace forestinv::trees
