#pragma once
// How a point-cloud map gets its semantic labels (config section "segment"):
// from labels already in the cloud, or from the geometric segmenter — ground
// by cell minima and a robust local surface, trunk by the verticality of local
// PCA in a height band and vertical continuity, the rest foliage or other.
#include <string>

namespace forestinv::config {

struct SegmentOptions {
  // "auto": the cloud's own labels when it has a `label` field or a LAS
  // classification with real classes in it, else geometric. "network": the
  // range-image network on the scans of a survey log (an error for a map
  // input or without a model). "geometric"; "labels" (an error when the cloud
  // has none). auto does not pick the network: its labelled map is the better
  // (held-out simulated survey, refined: mIoU 0.880 against the geometric
  // segmenter's 0.847, models/README.md), but the inventory built on it is the
  // same (paper-birch-25m: DBH RMSE 0.33 cm, F1 1.00 either way) and it costs
  // about a minute per 3-minute survey on 2 cores.
  std::string method = "auto";

  // --- Range-image network (survey logs) ---
  // Model file; empty takes the shipped models/<sensor>.pt.
  std::string model;
  // The log's sensor, naming the shipped model: "auto" (from the point layout:
  // Livox → mid360, Velodyne → vlp16, Ouster → os1-64) or a name.
  std::string sensor = "auto";
  // Label every n-th scan (1 = all): fewer scans are faster and still vote in
  // every voxel a neighbouring scan saw.
  int network_scan_stride = 1;
  // Scans with fewer points are labelled other without the network (counted).
  int network_min_points = 100;
  // Voting voxels of the label fusion (m) and the range at which a vote counts half (m).
  double fusion_voxel_m = 0.08;
  double fusion_range_scale_m = 15.0;
  // Also write every scan the network labelled to segment/scans/NNNNNN.pcd
  // (NNNNNN its index in the log; the sensor's frame, every field of the scan
  // plus `label` and `confidence`): to see what the network made of one scan,
  // or as a folder of labelled scans for train-seg and evaluate segmentation.
  bool write_scan_labels = false;
  // The network's fused trunk stays trunk only where the geometric segmenter,
  // run on the same map, agrees (segment/network_refinement.hpp).
  bool network_trunk_confirm = true;

  // --- Ground ---
  // Side of the square cells whose lowest points seed the ground (m): small
  // enough that most cells hold a bare-ground return, large enough that few are empty.
  double ground_cell_size_m = 0.5;
  // Radius of the local plane fitted through the cells' lowest points (m): wider
  // than the largest rock or shrub that hides the ground, narrow enough to follow
  // undulations.
  double ground_window_m = 2.0;
  // A cell's lowest point is ground when it lies at most this far above the local
  // plane (m); logs, rocks and shrub bottoms sit higher.
  double ground_seed_tolerance_m = 0.15;
  // ...and at most this far below it (m): lower ones are noise under the ground.
  double ground_below_tolerance_m = 0.5;
  // Points up to this height above the ground surface are ground (m): micro-relief,
  // litter and range noise.
  double ground_max_height_m = 0.12;

  // --- Local PCA ---
  // Side of the voxels whose moments the local PCA sums (m).
  double voxel_size_m = 0.08;
  // Radius of the PCA neighbourhood (m): the voxels whose centres lie this close
  // to a voxel's centre. About a stem's radius: a patch of bark is a curved
  // surface, a patch of foliage a scatter.
  double pca_radius_m = 0.2;
  // Neighbourhoods with fewer points give no features (the voxel is not trunk).
  int pca_min_points = 8;
  // Voxels whose neighbourhood holds at least this many points are judged again
  // at half the voxel size and radius (dense TLS: a stem thinner than the PCA
  // ball is a tube in it, neither surface nor line); 0 turns that off.
  int fine_scale_min_points = 64;

  // --- Trunk ---
  // Height band above the ground (m) where trunk seeds are looked for.
  double trunk_min_height_m = 0.3;
  double trunk_max_height_m = 6.0;
  // Largest angle between a bark patch's surface normal and the horizontal (deg),
  // or between a thin stem's line and the vertical.
  double trunk_max_tilt_deg = 20.0;
  // Largest scatter λ3 / (λ1 + λ2 + λ3) of a bark patch: foliage is volumetric.
  double trunk_max_scatter = 0.06;
  // A stem thinner than the PCA ball fills it as a tube: elongated along a near
  // vertical axis (linearity at least trunk_tube_min_linearity), round across it
  // (λ3 ≥ trunk_tube_min_roundness · λ2), with the radius √(λ2 + λ3) of a stem
  // (at most trunk_tube_max_radius_m). Sparse single scans of real stems look
  // like that more often than like a bark patch. 0 linearity turns it off.
  double trunk_tube_min_linearity = 0.45;
  double trunk_tube_min_roundness = 0.6;
  double trunk_tube_max_radius_m = 0.15;
  // A connected set of trunk voxels is kept when it spans at least this height (m):
  // branch-free stem sections are long and vertical, leaves that happen to be
  // vertical are isolated.
  double trunk_min_span_m = 1.0;
  // ...and holds at least this many points.
  int trunk_min_points = 30;
  // Kept trunk grows into neighbouring voxels whose normal is within this angle
  // of the horizontal (deg), up to trunk_grow_steps voxels away, and below
  // trunk_max_height_m + trunk_grow_above_m: the bark beside knots and branch
  // collars.
  double trunk_grow_tilt_deg = 35.0;
  int trunk_grow_steps = 3;
  double trunk_grow_above_m = 2.0;

  // --- Other ---
  // Points above the ground and below this height (m) in smooth, non-vertical
  // surfaces (scatter below other_max_scatter) are other: logs and rocks; with
  // debris on, only where it finds a log or rock (the rest become foliage).
  double other_max_height_m = 1.0;
  double other_max_scatter = 0.03;
  // Logs and rocks found as solid bumps over a fine ground surface
  // (segment/debris.hpp): 10 cm columns whose lowest
  // ground or other point lies more than debris_min_height_m above that
  // surface, in pieces of at least debris_min_area_m2, become other.
  bool debris = true;
  double debris_min_height_m = 0.03;
  double debris_min_area_m2 = 0.02;

  // --- Stem tracking (segment/stem_tracking.hpp) ---
  // Each stem found is followed up into the crown, slab by slab of
  // stem_tracking_slice_m, and down to the ground in 10 cm slabs: the points
  // within stem_tracking_tolerance_m of the circle fitted there become
  // trunk; stem_tracking_max_gap slabs in a row without a circle end it.
  bool stem_tracking = true;
  double stem_tracking_slice_m = 0.5;
  double stem_tracking_tolerance_m = 0.03;
  int stem_tracking_max_gap = 3;

  template <class V>
  void Visit(V& v) {
    v("method", method,
      "auto | network | geometric | labels (auto: the cloud's own labels, else geometric)");
    v("model", model, "range-image model file; empty = the shipped models/<sensor>.pt");
    v("sensor", sensor, "the log's sensor for the shipped model: auto | mid360 | vlp16 | os1-64 | ...");
    v("network_scan_stride", network_scan_stride, "label every n-th scan with the network (1 = all)");
    v("write_scan_labels", write_scan_labels,
      "network: also write each labelled scan to segment/scans/NNNNNN.pcd (sensor frame, label, confidence)");
    v("network_trunk_confirm", network_trunk_confirm,
      "keep the network's trunk only where the geometric segmenter agrees on the map");
    v("network_min_points", network_min_points, "scans with fewer points are labelled other without the network");
    v("fusion_voxel_m", fusion_voxel_m, "voxel size of the per-scan label vote (m)");
    v("fusion_range_scale_m", fusion_range_scale_m, "range at which a scan point's vote counts half (m)");
    v("ground_cell_size_m", ground_cell_size_m, "cell size of the lowest-point ground seeds (m)");
    v("ground_window_m", ground_window_m, "radius of the local ground plane fit (m)");
    v("ground_seed_tolerance_m", ground_seed_tolerance_m, "a cell's lowest point above the local plane by more is not ground (m)");
    v("ground_below_tolerance_m", ground_below_tolerance_m, "a cell's lowest point below the local plane by more is noise (m)");
    v("ground_max_height_m", ground_max_height_m, "points up to this height above the ground surface are ground (m)");
    v("voxel_size_m", voxel_size_m, "voxel size of the local PCA (m)");
    v("pca_radius_m", pca_radius_m, "radius of the local PCA neighbourhood (m)");
    v("pca_min_points", pca_min_points, "fewest points in a PCA neighbourhood");
    v("fine_scale_min_points", fine_scale_min_points,
      "neighbourhoods this dense are judged again at half the scale (0 = never)");
    v("trunk_min_height_m", trunk_min_height_m, "lowest height above ground of trunk seeds (m)");
    v("trunk_max_height_m", trunk_max_height_m, "highest height above ground of trunk seeds (m)");
    v("trunk_max_tilt_deg", trunk_max_tilt_deg, "largest tilt of a bark patch from vertical (deg)");
    v("trunk_max_scatter", trunk_max_scatter, "largest scatter l3/(l1+l2+l3) of a bark patch");
    v("trunk_tube_min_linearity", trunk_tube_min_linearity,
      "a thin stem filling the PCA ball: least linearity (0 = no tube rule)");
    v("trunk_tube_min_roundness", trunk_tube_min_roundness, "a thin stem filling the PCA ball: least l3/l2");
    v("trunk_tube_max_radius_m", trunk_tube_max_radius_m, "a thin stem filling the PCA ball: largest radius (m)");
    v("trunk_min_span_m", trunk_min_span_m, "smallest height span of a kept trunk piece (m)");
    v("trunk_min_points", trunk_min_points, "fewest points of a kept trunk piece");
    v("trunk_grow_tilt_deg", trunk_grow_tilt_deg, "largest tilt of voxels trunk grows into (deg)");
    v("trunk_grow_steps", trunk_grow_steps, "voxels trunk grows by");
    v("trunk_grow_above_m", trunk_grow_above_m, "trunk grows up to this far above trunk_max_height_m (m)");
    v("other_max_height_m", other_max_height_m, "highest point of logs and rocks above ground (m)");
    v("other_max_scatter", other_max_scatter, "largest scatter of a log or rock surface patch");
    v("debris", debris, "find logs and rocks (other) as solid bumps over the ground");
    v("debris_min_height_m", debris_min_height_m, "a column of debris has no point lower than this above the ground (m)");
    v("debris_min_area_m2", debris_min_area_m2, "smallest area of a log or rock seen from above (m2)");
    v("stem_tracking", stem_tracking, "follow each stem up into the crown and down to the ground and label its bark trunk");
    v("stem_tracking_slice_m", stem_tracking_slice_m, "height of the slabs a stem is followed by (m)");
    v("stem_tracking_tolerance_m", stem_tracking_tolerance_m, "bark points lie within this of a slab's circle (m)");
    v("stem_tracking_max_gap", stem_tracking_max_gap, "slabs in a row without a circle that end a stem");
  }
  bool Check(std::string* why) const;
};

}  // namespace forestinv::config
