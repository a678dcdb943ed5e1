#pragma once
// The stem map: trees as circles over the DEM hillshade, north up, with a
// scale bar, a north arrow and a legend, as PNG bytes (canvas.hpp says why PNG).
//
// The map frame is placed through the DEM's georeference (raster.hpp: column
// c spans x ∈ [origin_x_m + c·cell, ...), row 0 the northern edge) at one
// scale for x and y. The extent covers the DEM, every tree with a position
// and the plot polygon, with a margin. Circle radius grows in proportion to
// DBH (StemMapRadiusPx; exaggerated, not to the map's scale, or a 30 cm stem
// on a 50 m plot would be a dot), green for "ok", orange for flagged trees;
// failed trees (no DBH) are red crosses; flagged and failed trees are
// labelled with their tree_id. Same inputs, same bytes.
#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "forestinv/core/raster.hpp"
#include "forestinv/dem/hillshade.hpp"
#include "forestinv/report/tree_table.hpp"

namespace forestinv::report {

// Where the map puts world coordinates: pixel = ((x − x_min_m)·px_per_m,
// (y_max_m − y)·px_per_m), with (0, 0) the top-left pixel's corner.
struct MapFrame {
  double x_min_m = 0, y_max_m = 0, px_per_m = 1;
  int width_px = 0, height_px = 0;
  double PixelX(double x_m) const { return (x_m - x_min_m) * px_per_m; }
  double PixelY(double y_m) const { return (y_max_m - y_m) * px_per_m; }
};

// The frame StemMapPng draws in: the extent described above with a 4 %
// margin (at least 1 m), its longer side `size_px` pixels. Without a DEM,
// trees or polygon: 20 m × 20 m around the origin.
MapFrame StemMapFrame(const std::vector<TreeRow>& rows, const Raster& dem,
                      const std::vector<Eigen::Vector2d>& polygon_m, int size_px);

// Radius of a tree's circle (px) on a map whose longer side is size_px:
// DBH · size_px / 4000, at least 2.5 px (a 40 cm stem is 10 px on 1000 px).
double StemMapRadiusPx(double dbh_cm, int size_px);

// The image is MapFrame's width (at least 720 px, the legend's) and its
// height plus a 44 px strip below the map with the scale bar and legend. `hillshade` must be the hillshade of
// `dem` (same width and height) or empty (no DEM: a plain background); Error otherwise. `polygon_m` (the plot
// area) is outlined when it has three or more vertices.
std::vector<uint8_t> StemMapPng(const std::vector<TreeRow>& rows, const Raster& dem,
                                const dem::HillshadeImage& hillshade,
                                const std::vector<Eigen::Vector2d>& polygon_m, int size_px);

}  // namespace forestinv::report
