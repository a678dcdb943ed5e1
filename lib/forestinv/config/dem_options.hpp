#pragma once
// How the normalize-dem stage builds the terrain model (config section "dem"):
// ground points are thinned, points standing above their neighbours are
// rejected, the rest are triangulated (Delaunay TIN) and the TIN is sampled at
// raster cell centres, following the paper's 0.5 m TIN-interpolated DEM.
#include <string>

namespace forestinv::config {

struct DemOptions {
  // DEM raster cell size; the paper normalises heights with a 0.5 m DEM.
  double cell_size_m = 0.5;
  // Ground points are thinned to the lowest one per square cell of this size
  // before triangulation: a TIN denser than ~1/10 of the DEM cell adds time, not detail.
  double thin_cell_m = 0.1;
  // Radius of the neighbourhood a thinned point is compared with.
  double neighbour_radius_m = 0.5;
  // Radius of the wider window the ground slope is taken from for that
  // comparison: points along a data edge see neighbours on one side only, and
  // only a wide window tells a slope from a cluster of raised points.
  double slope_radius_m = 3.0;
  // A point more than this above the lower-envelope plane of its neighbours is
  // rejected (low vegetation, logs, rock tops labelled ground).
  double max_above_neighbours_m = 0.15;
  // A point more than this below that plane is rejected (multipath, noise below ground).
  double max_below_neighbours_m = 0.5;
  // A point with fewer neighbours than this is kept unjudged (too little support).
  int min_neighbours = 6;
  // Triangles with an edge longer than this are not interpolated (lidR's
  // max_edge): across a large data gap (the blind zone around a low-mounted
  // sensor, a clearing's shadow) a long triangle joins far-apart ground linearly,
  // while a plane fitted to the nearest ground follows the terrain better.
  double max_tin_edge_m = 5.0;
  // Cells outside the TIN's convex hull are filled when their centre is within
  // this distance of a ground point; farther ones are nodata.
  double max_extrapolation_m = 1.0;
  // Cells inside the hull whose centre is farther than this from every ground
  // point are nodata: they would be a guess across a data gap, not a measurement.
  double max_distance_to_ground_m = 2.0;
  // Points over nodata cells take their height above ground from the DEM
  // grown into the nodata by up to this distance (m) from the data (the written
  // DEM keeps its nodata); 0 leaves their height unknown (NaN), and such
  // points take no part in finding stems.
  double height_fill_m = 10.0;
  // Hillshade preview light: azimuth clockwise from north, altitude above the horizon.
  double hillshade_azimuth_deg = 315.0;
  double hillshade_altitude_deg = 45.0;

  template <class V>
  void Visit(V& v) {
    v("cell_size_m", cell_size_m, "DEM raster cell size (m)");
    v("thin_cell_m", thin_cell_m, "keep the lowest ground point per cell of this size (m)");
    v("neighbour_radius_m", neighbour_radius_m, "neighbourhood radius of the ground outlier check (m)");
    v("slope_radius_m", slope_radius_m, "window radius of the ground slope used by the outlier check (m)");
    v("max_above_neighbours_m", max_above_neighbours_m,
      "reject ground points this far above their neighbours' lower envelope (m)");
    v("max_below_neighbours_m", max_below_neighbours_m,
      "reject ground points this far below their neighbours' lower envelope (m)");
    v("min_neighbours", min_neighbours, "points with fewer neighbours are kept unjudged");
    v("max_tin_edge_m", max_tin_edge_m,
      "triangles with a longer edge are not interpolated; cells there use the nearest ground's plane (m)");
    v("max_extrapolation_m", max_extrapolation_m,
      "fill cells outside the TIN hull up to this distance from ground points (m)");
    v("max_distance_to_ground_m", max_distance_to_ground_m,
      "cells farther than this from every ground point are nodata (m)");
    v("height_fill_m", height_fill_m,
      "heights over nodata DEM cells come from the DEM grown this far into the nodata; 0 = NaN (m)");
    v("hillshade_azimuth_deg", hillshade_azimuth_deg, "hillshade sun azimuth, clockwise from north (deg)");
    v("hillshade_altitude_deg", hillshade_altitude_deg, "hillshade sun altitude above the horizon (deg)");
  }
  bool Check(std::string* why) const;
};

}  // namespace forestinv::config
