#pragma once
// The taper check across a stem's DBH slices: over the ±0.2 m around breast
// height a stem's radius changes along a straight line (a few millimetres per
// metre; the buttress flare has faded by 1 m). A slice whose circle is off
// that line caught a branch whorl, a wound, a neighbour or too little of the
// stem, and is left out.
#include <string>
#include <vector>

namespace forestinv::trees {

struct TaperSlice {
  double offset_m = 0;  // along the axis from breast height
  double radius_m = 0;
  double weight = 1;  // e.g. the slice's inlier count
};

struct TaperFit {
  bool valid = false;           // at least one slice left
  double radius_at_zero_m = 0;  // the line's radius at offset 0 (breast height)
  double slope = 0;             // radius change per metre of stem
  std::vector<bool> used;       // per input slice
  int num_used = 0;
  double max_residual_m = 0;  // largest |radius − line| of the slices used
  std::string reason;         // what was rejected and why
};

// Weighted least-squares line r = r0 + slope·offset; while a slice is more
// than max_residual_m off the line, or the slope exceeds max_slope, the
// slice farthest off is dropped — as long as three remain (two points always
// lie on a line; with two left a too steep slope drops both to the one whose
// weight is larger). One slice gives r0 = its radius, slope 0.
TaperFit FitTaper(const std::vector<TaperSlice>& slices, double max_residual_m, double max_slope);

}  // namespace forestinv::trees
