#pragma once
// How the fit-dbh stage measures each stem (config section "fit_dbh"): the stem
// axis from slice centres, circles fitted to thin slices cut perpendicular to
// that axis around breast height (RANSAC, then geometric least squares with a
// robust loss), a taper check across the slices, and the tree height from the
// points assigned to the stem. The paper fits one least-squares circle at 1.3 m.
#include <string>
#include <vector>

namespace forestinv::config {

struct FitDbhOptions {
  // Breast height, measured along the stem axis from where the axis meets the ground.
  double breast_height_m = 1.3;
  // Thickness (along the axis) of each slice fitted with a circle.
  double slice_thickness_m = 0.1;
  // Centres of the DBH slices relative to breast height, along the axis. The
  // taper line through their radii gives the DBH at breast height.
  std::vector<double> slice_offsets_m{-0.2, -0.1, 0.0, 0.1, 0.2};
  // Heights above the ground of the slices whose centres define the stem axis:
  // from axis_min_height_m to axis_max_height_m every axis_step_m.
  double axis_min_height_m = 0.5;
  double axis_max_height_m = 2.6;
  double axis_step_m = 0.3;
  // A fitted axis leaning more than this from the vertical is not believed
  // (too few or wrong slice centres): the stem is measured on a vertical axis.
  double max_lean_deg = 30.0;
  // RANSAC hypotheses (three-point circles) per slice; fewer when the inlier
  // share found so far makes ransac_confidence reachable sooner.
  int ransac_iterations = 300;
  // Probability that at least one hypothesis is drawn from inliers only.
  double ransac_confidence = 0.999;
  // A point within this distance of a circle supports it (≈ 2.5 σ of the range noise).
  double ransac_threshold_m = 0.025;
  // Robust loss of the geometric least-squares refinement: "huber", "cauchy" or "none".
  std::string robust_loss = "huber";
  // Residual (distance to the circle) where the robust loss stops being quadratic (≈ σ).
  double robust_loss_scale_m = 0.01;
  // Ceres iterations for one geometric circle refinement.
  int max_solver_iterations = 50;
  // Radii a stem circle may have; hypotheses outside are discarded.
  double min_radius_m = 0.02;
  double max_radius_m = 1.0;
  // A slice needs this many points (and inliers) to be fitted.
  int min_points = 12;
  // A stem is "ok" only when its slices' inliers span at least this angle around the centre.
  double min_arc_coverage_deg = 120.0;
  // Slices whose radius is farther than this from the taper line of the others are rejected.
  double max_taper_residual_m = 0.008;
  // The taper line may not change the radius faster than this (m of radius per m of stem).
  double max_taper_slope = 0.08;
  // A stem is "ok" only when at least this many DBH slices survive the taper check.
  int min_slices = 3;
  // A stem whose inlier RMSE exceeds this is flagged "poor_fit" (bark, branches, noise).
  double max_rmse_m = 0.02;
  // Remove the geometric fit's second-order bias (σ²/(2r) on a full circle, more on
  // a partial arc; trees/circle_bias.hpp).
  bool correct_radius_bias = true;
  // Noise model of that correction: "range" (LiDAR: noise along the line of
  // sight, taken as the direction the slice's arc faces; isotropic once the
  // arc closes beyond 330°) or "isotropic" (the same in every direction).
  std::string noise_model = "range";
  // Refit the DBH slices together with a shared second harmonic (an ellipse)
  // and take the DBH as that section's perimeter / π (trees/stem_section_fit.hpp).
  bool elliptic_section = true;
  // Prior standard deviation of that harmonic's amplitude, as a fraction of the radius.
  double ellipse_prior_fraction = 0.03;
  // Foliage farther than this horizontally from every stem axis belongs to no tree.
  double crown_radius_m = 4.0;
  // Tree height: this percentile of the heights of the tree's points (resists stray points).
  double height_percentile = 99.5;

  template <class V>
  void Visit(V& v) {
    v("breast_height_m", breast_height_m, "breast height along the stem axis above the ground (m)");
    v("slice_thickness_m", slice_thickness_m, "thickness of each fitted slice along the axis (m)");
    v("slice_offsets_m", slice_offsets_m, "DBH slice centres relative to breast height (m)");
    v("axis_min_height_m", axis_min_height_m, "lowest slice used to estimate the stem axis (m)");
    v("axis_max_height_m", axis_max_height_m, "highest slice used to estimate the stem axis (m)");
    v("axis_step_m", axis_step_m, "spacing of the axis slices (m)");
    v("max_lean_deg", max_lean_deg, "largest believable stem lean; beyond it a vertical axis is used (deg)");
    v("ransac_iterations", ransac_iterations, "most RANSAC hypotheses per slice");
    v("ransac_confidence", ransac_confidence, "RANSAC stops early once this confidence is reached");
    v("ransac_threshold_m", ransac_threshold_m, "inlier distance to a circle (m)");
    v("robust_loss", robust_loss, "robust loss of the geometric fit: huber | cauchy | none");
    v("robust_loss_scale_m", robust_loss_scale_m, "residual where the robust loss turns (m)");
    v("max_solver_iterations", max_solver_iterations, "Ceres iterations per circle refinement");
    v("min_radius_m", min_radius_m, "smallest stem radius accepted (m)");
    v("max_radius_m", max_radius_m, "largest stem radius accepted (m)");
    v("min_points", min_points, "fewest points (and inliers) a slice needs");
    v("min_arc_coverage_deg", min_arc_coverage_deg, "arc the inliers must span for an ok stem (deg)");
    v("max_taper_residual_m", max_taper_residual_m, "reject slices this far off the taper line (m)");
    v("max_taper_slope", max_taper_slope, "largest radius change per metre of stem");
    v("min_slices", min_slices, "fewest consistent DBH slices for an ok stem");
    v("max_rmse_m", max_rmse_m, "largest inlier RMSE of an ok stem (m)");
    v("correct_radius_bias", correct_radius_bias, "subtract the geometric circle fit's second-order bias");
    v("noise_model", noise_model,
      "noise of the bias correction: range (along the line of sight) | isotropic");
    v("elliptic_section", elliptic_section, "fit the DBH slices with a shared ellipse (second harmonic)");
    v("ellipse_prior_fraction", ellipse_prior_fraction,
      "prior sd of the ellipse harmonic, fraction of the radius");
    v("crown_radius_m", crown_radius_m,
      "foliage within this horizontal distance of a stem axis joins it (m)");
    v("height_percentile", height_percentile, "tree height = this percentile of its point heights");
  }
  bool Check(std::string* why) const;
};

}  // namespace forestinv::config
