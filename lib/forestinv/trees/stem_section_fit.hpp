#pragma once
// The stem section as more than a circle. A stem is rarely round (1 − minor/
// major of 5–10 % is common), and a circle fitted to the half of an ellipse a
// single pass sees takes the curvature of that half: seen on the flat side it
// is too large, seen on the narrow side too small — by several millimetres of
// radius, the largest error left once noise bias is removed. So the DBH slices
// are refitted together with a radius per slice and one shared second
// harmonic, ρ(θ) = r_k + a·cos 2θ + b·sin 2θ about each slice's centre (the
// first harmonic is the centre itself): an ellipse to first order in its
// eccentricity, with the same shape and orientation over the slices' 0.4 m.
// On a short arc the harmonic is barely observable, so it has a Gaussian
// prior, zero mean and standard deviation ellipse_prior_fraction · r: the
// data decide where they can, and the fit falls back to circles where they
// cannot. The DBH is then the perimeter of that section / π — the diameter a
// tape reads (a tape follows the convex outline; this one is convex).
#include <Eigen/Core>
#include <vector>

#include "forestinv/config/fit_dbh_options.hpp"
#include "forestinv/trees/circle_fit.hpp"

namespace forestinv::trees {

struct SectionSlice {
  std::vector<Eigen::Vector2d> inliers_m;  // the slice's inliers, slice-plane coordinates
  CircleFit circle;                        // its circle fit (the start)
};

struct SectionFit {
  bool converged = false;
  std::vector<Eigen::Vector2d> centres_m;                // per slice
  std::vector<double> radii_m;                           // per slice: the mean radius r_k
  Eigen::Vector2d harmonic_m = Eigen::Vector2d::Zero();  // (a, b) of the shared second harmonic
  double rmse_m = 0;                                     // RMS of the section residuals, all slices
};

// The joint fit (Ceres, robust loss as configured), its radii and centres
// corrected for the second-order bias of each slice (BiasUnderNoise on the
// slice with the harmonic taken out, one noise model fitted to all slices). Needs at least one slice; not
// converged when the solver fails.
SectionFit FitStemSection(const std::vector<SectionSlice>& slices, const config::FitDbhOptions& options);

// Perimeter of ρ(θ) = r + a·cos 2θ + b·sin 2θ (m).
double SectionGirthM(double radius_m, const Eigen::Vector2d& harmonic_m);

// 1 − minor/major of the section's ellipse, (2·|h|) / (r + |h|).
double SectionEllipticity(double radius_m, const Eigen::Vector2d& harmonic_m);

}  // namespace forestinv::trees
