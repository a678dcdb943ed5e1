#include "forestinv/trees/stem_fit.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "forestinv/core/error.hpp"
#include "forestinv/core/semantic_class.hpp"
#include "forestinv/trees/circle_fit.hpp"
#include "forestinv/trees/ransac_circle.hpp"
#include "forestinv/trees/stem_axis_fit.hpp"
#include "forestinv/trees/stem_section_fit.hpp"
#include "forestinv/trees/taper_check.hpp"

namespace forestinv::trees {

namespace {

constexpr double kPi = 3.14159265358979323846;
// Slice numbers for the DBH slices' seeds, clear of the axis slices' numbers.
constexpr uint64_t kDbhSliceSeedBase = 1u << 20;

struct DbhSlice {
  double offset_m = 0;
  std::vector<Eigen::Vector2d> points_m;  // slice-plane coordinates
  CircleFit circle;
};

std::string Format(const char* fmt, double a, double b = 0, double c = 0, double d = 0) {
  char buf[256];
  std::snprintf(buf, sizeof buf, fmt, a, b, c, d);
  return buf;
}

void CheckOptions(const config::FitDbhOptions& options) {
  std::string why;
  if (!options.Check(&why)) throw Error("fit_dbh." + why);
}

// The stem's trunk points up to the highest slice, and the ground under each.
void GatherPoints(const PointCloud& map, const std::vector<uint32_t>& indices, int32_t tree_id, double top_m,
                  std::vector<Eigen::Vector3d>* points, std::vector<Eigen::Vector3d>* ground) {
  const PointField* height = map.FindField("height_m");
  if (height == nullptr) {
    throw Error("fit-dbh: the map has no height_m field (heights above the DEM come from normalize-dem)");
  }
  const PointField* label = map.FindField("label");
  const double trunk = static_cast<double>(SemanticClass::kTrunk);
  for (uint32_t i : indices) {
    if (i >= map.size()) {
      throw Error("fit-dbh: tree " + std::to_string(tree_id) + ": point index " + std::to_string(i) +
                  " outside the map (" + std::to_string(map.size()) + " points)");
    }
    if (label != nullptr && label->values[i] != trunk) continue;
    const double h = height->values[i];
    if (!std::isfinite(h) || h > top_m) continue;
    points->push_back(map.xyz[i]);
    ground->emplace_back(map.xyz[i].x(), map.xyz[i].y(), map.xyz[i].z() - h);
  }
}

void SetQuality(const char* quality, const std::string& reason, StemFit* fit) {
  fit->quality = quality;
  fit->reason = reason;
  fit->ok = fit->quality == "ok";
}

StemFit FitStemChecked(const PointCloud& map, const std::vector<uint32_t>& point_indices, int32_t tree_id,
                       const config::FitDbhOptions& options, uint64_t seed) {
  StemFit fit;
  fit.tree_id = tree_id;
  double top_m = options.axis_max_height_m;
  for (double o : options.slice_offsets_m) top_m = std::max(top_m, options.breast_height_m + o);
  top_m += options.slice_thickness_m;
  std::vector<Eigen::Vector3d> points, ground;
  GatherPoints(map, point_indices, tree_id, top_m, &points, &ground);
  if (!points.empty()) {
    // Until a fit says better: the points' centroid, so a tree without a DBH
    // still has a place in the table and on the stem map.
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    for (const auto& p : points) mean += p;
    fit.breast_height_centre_m = mean / static_cast<double>(points.size());
  }
  if (static_cast<int>(points.size()) < options.min_points) {
    SetQuality("few_points",
               std::to_string(points.size()) + " trunk points below " + Format("%.2f m", top_m) +
                   " (min_points " + std::to_string(options.min_points) + ")",
               &fit);
    return fit;
  }

  const uint64_t stem_seed = MixSeed(seed, static_cast<uint64_t>(static_cast<int64_t>(tree_id)));
  const AxisFit axis = EstimateStemAxis(points, FitGroundPlane(ground), options, stem_seed);
  fit.base_m = axis.axis.base_m;
  fit.axis_direction = axis.axis.direction;
  fit.lean_deg = axis.axis.LeanDeg();
  fit.breast_height_centre_m = axis.axis.PointAt(options.breast_height_m);  // the axis until the slices refine it

  std::vector<DbhSlice> slices;
  int zone_points = 0, slices_with_points = 0;
  std::vector<TaperSlice> taper_in;
  std::vector<size_t> taper_slice;  // index into slices of each taper input
  for (size_t k = 0; k < options.slice_offsets_m.size(); ++k) {
    DbhSlice slice;
    slice.offset_m = options.slice_offsets_m[k];
    slice.points_m =
        CutSlice(points, axis.axis, options.breast_height_m + slice.offset_m, options.slice_thickness_m);
    slice.circle = FitCircle(slice.points_m, options, MixSeed(stem_seed, kDbhSliceSeedBase + k));
    zone_points += slice.circle.num_points;
    slices_with_points += slice.circle.num_points >= options.min_points ? 1 : 0;
    if (slice.circle.converged) {
      taper_in.push_back(
          {slice.offset_m, slice.circle.radius_m, static_cast<double>(slice.circle.num_inliers)});
      taper_slice.push_back(slices.size());
    }
    slices.push_back(slice);
  }
  const std::string axis_note = axis.valid ? "" : "; axis: " + axis.reason;
  const int num_slices = static_cast<int>(slices.size());
  if (slices_with_points == 0) {
    SetQuality("few_points",
               "no DBH slice has min_points (" + std::to_string(options.min_points) + ") points; " +
                   std::to_string(zone_points) + " points in the DBH slices" + axis_note,
               &fit);
    return fit;
  }
  if (taper_in.empty()) {
    SetQuality("no_convergence", "no DBH slice gave a circle" + axis_note, &fit);
    return fit;
  }

  TaperFit taper = FitTaper(taper_in, options.max_taper_residual_m, options.max_taper_slope);
  fit.dbh_m = 2.0 * taper.radius_at_zero_m;
  double sum_sq = 0, coverage = 0;
  Eigen::Vector2d centre = Eigen::Vector2d::Zero();
  std::vector<size_t> used;  // indices into taper_in
  for (size_t j = 0; j < taper_in.size(); ++j) {
    if (!taper.used[j]) continue;
    used.push_back(j);
    const CircleFit& c = slices[taper_slice[j]].circle;
    ++fit.slices_used;
    fit.num_points += c.num_points;
    fit.num_inliers += c.num_inliers;
    sum_sq += c.rmse_m * c.rmse_m * c.num_inliers;
    coverage += c.arc_coverage_deg;
    centre += c.num_inliers * c.centre_m;
  }
  fit.rmse_m = std::sqrt(sum_sq / std::max(1, fit.num_inliers));
  fit.arc_coverage_deg = coverage / std::max(1, fit.slices_used);
  if (options.elliptic_section && !used.empty()) {
    // The consistent slices refitted as one elliptical section
    // (stem_section_fit.hpp); the taper line through their new radii.
    std::vector<SectionSlice> section_in;
    for (size_t j : used) {
      const DbhSlice& slice = slices[taper_slice[j]];
      SectionSlice in;
      in.circle = slice.circle;
      for (int i : CircleInliers(slice.points_m, slice.circle.centre_m, slice.circle.radius_m,
                                 options.ransac_threshold_m)) {
        in.inliers_m.push_back(slice.points_m[static_cast<size_t>(i)]);
      }
      section_in.push_back(std::move(in));
    }
    const SectionFit section = FitStemSection(section_in, options);
    if (section.converged) {
      std::vector<TaperSlice> refit;
      centre.setZero();
      for (size_t u = 0; u < used.size(); ++u) {
        refit.push_back({taper_in[used[u]].offset_m, section.radii_m[u], taper_in[used[u]].weight});
        centre += taper_in[used[u]].weight * section.centres_m[u];
      }
      const TaperFit line = FitTaper(refit, options.max_taper_residual_m, options.max_taper_slope);
      if (line.valid) {
        fit.dbh_m = SectionGirthM(line.radius_at_zero_m, section.harmonic_m) / kPi;
        fit.ellipticity = SectionEllipticity(line.radius_at_zero_m, section.harmonic_m);
        fit.rmse_m = section.rmse_m;
        taper.slope = line.slope;
      }
    }
  }
  fit.breast_height_centre_m =
      axis.axis.FromSlice(options.breast_height_m, centre / std::max(1, fit.num_inliers));

  const std::string summary =
      std::to_string(fit.slices_used) + " of " + std::to_string(num_slices) + " slices, " +
      Format("arc %.0f deg, rmse %.1f mm, taper %.1f mm/m, lean %.1f deg", fit.arc_coverage_deg,
             fit.rmse_m * 1e3, taper.slope * 1e3, fit.lean_deg) +
      (taper.reason.empty() ? "" : "; " + taper.reason) + axis_note;
  if (slices_with_points < options.min_slices) {
    SetQuality("few_points",
               "only " + std::to_string(slices_with_points) + " of " + std::to_string(num_slices) +
                   " DBH slices have min_points points (min_slices " + std::to_string(options.min_slices) +
                   "); " + summary,
               &fit);
  } else if (static_cast<int>(taper_in.size()) < options.min_slices) {
    SetQuality("no_convergence",
               "only " + std::to_string(taper_in.size()) + " of " + std::to_string(num_slices) +
                   " DBH slices gave a circle (min_slices " + std::to_string(options.min_slices) + "); " +
                   summary,
               &fit);
  } else if (fit.arc_coverage_deg < options.min_arc_coverage_deg) {
    SetQuality("partial_arc",
               Format("inliers span %.0f deg (min_arc_coverage_deg %.0f); ", fit.arc_coverage_deg,
                      options.min_arc_coverage_deg) +
                   summary,
               &fit);
  } else if (fit.slices_used < options.min_slices) {
    SetQuality("inconsistent_taper",
               std::to_string(fit.slices_used) + " slices agree with one taper line (min_slices " +
                   std::to_string(options.min_slices) + "); " + summary,
               &fit);
  } else if (fit.rmse_m > options.max_rmse_m) {
    SetQuality(
        "poor_fit",
        Format("rmse %.1f mm (max_rmse_m %.1f mm); ", fit.rmse_m * 1e3, options.max_rmse_m * 1e3) + summary,
        &fit);
  } else {
    SetQuality("ok", summary, &fit);
  }
  return fit;
}

}  // namespace

StemFit FitStem(const PointCloud& map, const std::vector<uint32_t>& point_indices, int32_t tree_id,
                const config::FitDbhOptions& options, uint64_t seed) {
  CheckOptions(options);
  return FitStemChecked(map, point_indices, tree_id, options, seed);
}

std::vector<StemFit> FitStems(const PointCloud& map, const std::vector<StemPoints>& stems,
                              const config::FitDbhOptions& options, uint64_t seed) {
  CheckOptions(options);
  std::vector<StemFit> out(stems.size());
  // One stem per task: stems differ a lot in cost, and each result depends
  // only on its own inputs, so the split cannot change any figure.
  tbb::parallel_for(tbb::blocked_range<size_t>(0, stems.size(), 1), [&](const tbb::blocked_range<size_t>& r) {
    for (size_t i = r.begin(); i != r.end(); ++i) {
      out[i] = FitStemChecked(map, stems[i].point_indices, stems[i].tree_id, options, seed);
    }
  });
  return out;
}

}  // namespace forestinv::trees
