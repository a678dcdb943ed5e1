#pragma once
// GDAL's half of the io module, behind an interface: GeoTIFF rasters and
// coordinate reference systems. GDAL links ~115 libraries that every process
// would load and relocate at start-up (~90 ms, most of `forestinv --help`), so
// lib/forestinv/io_gdal/ is built as the plugin libforestinv_gdal.so, loaded
// the first time a raster or a CRS is read or written (core/plugin.hpp).
// Callers use geotiff.hpp and crs.hpp, not this.
#include <string>

#include "forestinv/core/raster.hpp"

namespace forestinv::io {

class GdalBackend {
 public:
  virtual ~GdalBackend() = default;
  // As in geotiff.hpp; errors name the path.
  virtual void WriteGeoTiff(const std::string& path, const Raster& raster, const std::string& crs_wkt) const = 0;
  virtual Raster ReadGeoTiff(const std::string& path, std::string* crs_wkt) const = 0;
  // As in crs.hpp, for a code > 0 and a non-empty WKT.
  virtual std::string CrsWktOfEpsg(int code) const = 0;
  virtual int EpsgOfCrsWkt(const std::string& wkt) const = 0;
};

// Bumped whenever GdalBackend (or Raster) changes, so a stale plugin is refused.
inline constexpr int kGdalBackendAbi = 1;
inline constexpr const char* kGdalBackendEntry = "forestinv_gdal_backend";
inline constexpr const char* kGdalPluginFile = "libforestinv_gdal.so";

// Loads the plugin once; throws Error (see LoadPlugin) when it cannot.
const GdalBackend& Gdal();

}  // namespace forestinv::io
