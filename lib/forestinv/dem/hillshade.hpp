#pragma once
// A shaded-relief image of a DEM for previews: the ground lit by a distant sun,
// slope from Horn's (1981) 3×3 finite differences, brightness the cosine of the
// angle between the surface normal and the sun (the standard hillshade of
// GDAL/ESRI). PNG writing is I/O and lives elsewhere.
#include <cstdint>
#include <vector>

#include "forestinv/core/raster.hpp"

namespace forestinv::dem {

struct HillshadeImage {
  int width = 0, height = 0;
  std::vector<uint8_t> values;  // row-major, row 0 north; 0 = nodata, 1–255 = dark to lit
};

// Sun azimuth clockwise from north, altitude above the horizon (defaults: the
// cartographic convention, light from the north-west at 45°). Nodata cells are
// 0; a nodata neighbour (or the raster edge) is replaced by the cell itself.
HillshadeImage Hillshade(const Raster& dem, double azimuth_deg = 315.0, double altitude_deg = 45.0);

}  // namespace forestinv::dem
