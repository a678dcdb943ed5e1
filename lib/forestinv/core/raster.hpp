#pragma once
// A north-up raster on a regular grid (DEMs, coverage maps). Row 0 is the
// northern edge (largest y), as in GeoTIFF; cell (row, col) covers
// x ∈ [origin_x_m + col·cell, origin_x_m + (col+1)·cell) and
// y ∈ (origin_y_m − (row+1)·cell, origin_y_m − row·cell].
#include <cmath>
#include <limits>
#include <vector>

namespace forestinv {

struct Raster {
  int width = 0, height = 0;
  double origin_x_m = 0;  // west edge
  double origin_y_m = 0;  // north edge
  double cell_size_m = 1;
  float nodata = -9999.0f;
  std::vector<float> values;  // row-major, width × height

  Raster() = default;
  Raster(int w, int h, double x0, double y0, double cell, float fill)
      : width(w), height(h), origin_x_m(x0), origin_y_m(y0), cell_size_m(cell),
        values(static_cast<size_t>(w) * h, fill) {}

  float& At(int row, int col) { return values[static_cast<size_t>(row) * width + col]; }
  float At(int row, int col) const { return values[static_cast<size_t>(row) * width + col]; }
  bool IsNodata(float v) const { return v == nodata || std::isnan(v); }
  // Centre of a cell in world coordinates.
  double CellCentreX(int col) const { return origin_x_m + (col + 0.5) * cell_size_m; }
  double CellCentreY(int row) const { return origin_y_m - (row + 0.5) * cell_size_m; }
  // Bilinear interpolation between cell centres; NaN outside or next to nodata.
  double Sample(double x_m, double y_m) const {
    const double fc = (x_m - origin_x_m) / cell_size_m - 0.5;
    const double fr = (origin_y_m - y_m) / cell_size_m - 0.5;
    int c0 = static_cast<int>(std::floor(fc)), r0 = static_cast<int>(std::floor(fr));
    // Clamp to the edge cells so the outer half-cell still interpolates.
    c0 = std::max(0, std::min(c0, width - 2));
    r0 = std::max(0, std::min(r0, height - 2));
    if (width < 2 || height < 2) return std::numeric_limits<double>::quiet_NaN();
    if (fc < -0.5 || fr < -0.5 || fc > width - 0.5 || fr > height - 0.5) {
      return std::numeric_limits<double>::quiet_NaN();
    }
    const double tx = std::max(0.0, std::min(1.0, fc - c0));
    const double ty = std::max(0.0, std::min(1.0, fr - r0));
    const float v00 = At(r0, c0), v01 = At(r0, c0 + 1), v10 = At(r0 + 1, c0), v11 = At(r0 + 1, c0 + 1);
    if (IsNodata(v00) || IsNodata(v01) || IsNodata(v10) || IsNodata(v11)) {
      return std::numeric_limits<double>::quiet_NaN();
    }
    return (1 - ty) * ((1 - tx) * v00 + tx * v01) + ty * ((1 - tx) * v10 + tx * v11);
  }
};

}  // namespace forestinv
