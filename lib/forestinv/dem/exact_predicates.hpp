#pragma once
// Exact geometric predicates for the Delaunay TIN. Coordinates are snapped to
// an integer grid (GridFrame, 0.1 mm by default) so orientation and incircle
// signs can be computed exactly with integer arithmetic: no epsilon decides
// topology, and grid-aligned, collinear or cocircular inputs (a regular
// point grid is all four) cannot make the triangulation inconsistent.
// The snap moves a point by at most half a quantum, far below DEM accuracy.
#include <cstdint>

namespace forestinv::dem {

struct GridPoint {
  int64_t x = 0, y = 0;
  bool operator==(const GridPoint& o) const { return x == o.x && y == o.y; }
  bool operator!=(const GridPoint& o) const { return !(*this == o); }
};

// Maps metres to grid units. Points inside the frame's box get coordinates in
// [0, kMaxInsertSpan], the range InCircle is exact for; any other point is
// clamped to ±kMaxQuerySpan, the range Orient is exact for.
class GridFrame {
 public:
  static constexpr int64_t kMaxInsertSpan = int64_t{1} << 27;
  static constexpr int64_t kMaxQuerySpan = int64_t{1} << 30;
  static constexpr double kDefaultQuantumM = 1e-4;

  GridFrame() = default;
  // The frame of the box [min_x, max_x] × [min_y, max_y]; the quantum grows past
  // kDefaultQuantumM only for boxes wider than kMaxInsertSpan quanta (13 km).
  GridFrame(double min_x_m, double min_y_m, double max_x_m, double max_y_m);

  GridPoint ToGrid(double x_m, double y_m) const;
  double ToX(int64_t gx) const { return origin_x_m_ + static_cast<double>(gx) * quantum_m_; }
  double ToY(int64_t gy) const { return origin_y_m_ + static_cast<double>(gy) * quantum_m_; }
  double quantum_m() const { return quantum_m_; }

 private:
  double origin_x_m_ = 0, origin_y_m_ = 0;
  double quantum_m_ = kDefaultQuantumM;
};

// +1 when a, b, c turn counter-clockwise, −1 clockwise, 0 when collinear.
// Exact for coordinate differences below 2^31 (int64 products).
int Orient(const GridPoint& a, const GridPoint& b, const GridPoint& c);

// For counter-clockwise a, b, c: +1 when d is strictly inside their
// circumcircle, 0 on it, −1 outside. Exact for coordinate differences below
// 2^27: a floating-point filter answers when it can prove the sign, 128-bit
// integers otherwise (Shewchuk's adaptive idea, with a plain exact fallback).
int InCircle(const GridPoint& a, const GridPoint& b, const GridPoint& c, const GridPoint& d);

// True when c lies strictly between a and b on the line through them
// (callers establish collinearity first).
bool StrictlyBetween(const GridPoint& a, const GridPoint& b, const GridPoint& c);

}  // namespace forestinv::dem
