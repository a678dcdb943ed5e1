#pragma once
// The plugin's GDAL code (see io/gdal_backend.hpp for the contracts).
#include <string>

#include "forestinv/core/raster.hpp"

namespace forestinv::io::gdal {

// Registers GDAL's drivers and silences its own error printing, once (every
// entry below calls it).
void Initialise();

void WriteGeoTiff(const std::string& path, const Raster& raster, const std::string& crs_wkt);
Raster ReadGeoTiff(const std::string& path, std::string* crs_wkt);
std::string CrsWktOfEpsg(int code);
int EpsgOfCrsWkt(const std::string& wkt);

}  // namespace forestinv::io::gdal
