#pragma once
// Rasters as single-band float32 GeoTIFF through GDAL.
#include <string>

#include "forestinv/core/raster.hpp"

namespace forestinv::io {

// `crs_wkt` may be empty (a local, unreferenced frame). Throws Error naming the path.
void WriteGeoTiff(const std::string& path, const Raster& raster, const std::string& crs_wkt = "");
// Reads band 1 as float32. Throws Error naming the path.
Raster ReadGeoTiff(const std::string& path, std::string* crs_wkt = nullptr);

}  // namespace forestinv::io
