#pragma once
// How trunk points become stems (config section "cluster"): DBSCAN of the trunk
// points in a height band above ground, the paper's base-height rule, and the
// split/merge repairs for touching stems and occluded ones.
#include <cstdint>
#include <string>

namespace forestinv::config {

struct ClusterOptions {
  // DBSCAN neighbourhood radius ε: wide enough to bridge the scan-line spacing on
  // a stem a few metres from the path, narrower than the gap between stems.
  double eps_m = 0.12;
  // DBSCAN MinPts: neighbours within eps_m (the point itself included) that make
  // a point a core point.
  int min_points = 6;
  // Lowest height above ground of the clustered trunk points: above litter, stumps
  // and the root flare, which join neighbouring stems.
  double band_min_height_m = 0.5;
  // Highest height above ground of the clustered trunk points: below the crown,
  // where branches would join stems.
  double band_max_height_m = 3.0;
  // The paper's Z threshold: a cluster whose lowest point is higher than this
  // above ground is a branch or crown piece, not a stem, and is discarded.
  double max_base_height_m = 1.5;
  // Stems (after splitting and merging) with fewer points are discarded.
  int min_cluster_points = 40;
  // Stems spanning less height than this (m) are discarded: a shrub or a piece
  // of debris that segmentation called trunk is a short blob, and a stem seen
  // over less than this gives no diameter at breast height either.
  double min_height_span_m = 0.5;
  // Height of the lowest part of a stem whose section centre places it (m above
  // the stem's lowest point); the base position is also the sort key of tree ids.
  double base_slice_m = 0.5;

  // Splitting a cluster that holds two touching stems tests horizontal slices this
  // far apart (m) across the band.
  double split_slice_step_m = 0.25;
  // Thickness of a tested slice (m): thin enough that a leaning stem stays a circle.
  double split_slice_thickness_m = 0.15;
  // A slice with fewer points is not tested.
  int split_min_slice_points = 30;
  // A slice votes "two or more stems" when one circle fits it worse than this RMS (m)...
  double split_min_rms_m = 0.02;
  // ...and k ≥ 2 circles fit it with RMS below this fraction of the one-circle RMS.
  double split_max_rms_ratio = 0.4;
  // Smallest radius of either circle of a two-stem slice (m): smaller ones fit noise.
  double split_min_radius_m = 0.03;
  // Largest radius of either circle of a two-stem slice (m): larger ones fit a flat arc.
  double split_max_radius_m = 0.6;
  // Slices that must vote "two or more stems" (and at least half of the tested
  // ones) for a split: one slice can be fooled by a branch stub.
  int split_min_votes = 2;
  // Most stems one cluster splits into at a time (multi-stemmed birches have 2–4);
  // 1 turns splitting off.
  int split_max_stems = 3;

  // Merging pieces of one stem broken along its axis by occlusion: the vertical gap
  // between them may be at most merge_max_gap_m (m)...
  double merge_max_gap_m = 1.2;
  // ...they may overlap vertically by at most merge_max_overlap_m (m)...
  double merge_max_overlap_m = 0.3;
  // ...each piece's section centre lies within merge_max_offset_m of the other's axis (m)...
  double merge_max_offset_m = 0.15;
  // ...and their axes differ by at most merge_max_angle_deg (when both are elongated).
  double merge_max_angle_deg = 15.0;

  template <class V>
  void Visit(V& v) {
    v("eps_m", eps_m, "DBSCAN neighbourhood radius (m)");
    v("min_points", min_points, "DBSCAN MinPts: neighbours (self included) that make a core point");
    v("band_min_height_m", band_min_height_m, "lowest height above ground of clustered trunk points (m)");
    v("band_max_height_m", band_max_height_m, "highest height above ground of clustered trunk points (m)");
    v("max_base_height_m", max_base_height_m,
      "discard a cluster whose lowest point is higher above ground than this (m)");
    v("min_cluster_points", min_cluster_points, "discard stems with fewer points");
    v("min_height_span_m", min_height_span_m, "discard stems spanning less height above ground (m)");
    v("base_slice_m", base_slice_m, "lowest part of a stem whose section centre places it (m)");
    v("split_slice_step_m", split_slice_step_m, "spacing of the slices tested for two stems (m)");
    v("split_slice_thickness_m", split_slice_thickness_m, "thickness of a tested slice (m)");
    v("split_min_slice_points", split_min_slice_points, "a slice with fewer points is not tested");
    v("split_min_rms_m", split_min_rms_m, "a slice votes several stems when one circle fits worse than this (m)");
    v("split_max_rms_ratio", split_max_rms_ratio,
      "... and k >= 2 circles fit with RMS below this fraction of the one-circle RMS");
    v("split_min_radius_m", split_min_radius_m, "smallest radius of a split stem's circle (m)");
    v("split_max_radius_m", split_max_radius_m, "largest radius of a split stem's circle (m)");
    v("split_min_votes", split_min_votes, "slices that must vote two or more stems for a split");
    v("split_max_stems", split_max_stems, "most stems one cluster splits into (1 = no splitting)");
    v("merge_max_gap_m", merge_max_gap_m, "largest vertical gap between merged pieces of a stem (m)");
    v("merge_max_overlap_m", merge_max_overlap_m, "largest vertical overlap of merged pieces (m)");
    v("merge_max_offset_m", merge_max_offset_m, "largest distance of a piece's section centre from the other's axis (m)");
    v("merge_max_angle_deg", merge_max_angle_deg, "largest angle between merged pieces' axes (deg)");
  }
  bool Check(std::string* why) const;
};

}  // namespace forestinv::config
