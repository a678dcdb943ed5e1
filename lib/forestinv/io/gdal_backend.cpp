#include "forestinv/io/gdal_backend.hpp"

#include "forestinv/core/plugin.hpp"
#include "forestinv/io/crs.hpp"
#include "forestinv/io/geotiff.hpp"

namespace forestinv::io {

const GdalBackend& Gdal() {
  static LazyPlugin<GdalBackend> plugin(kGdalPluginFile, kGdalBackendEntry, kGdalBackendAbi,
                                        "GeoTIFF rasters and coordinate systems (GDAL)");
  return plugin.Get();
}

void WriteGeoTiff(const std::string& path, const Raster& raster, const std::string& crs_wkt) {
  Gdal().WriteGeoTiff(path, raster, crs_wkt);
}

Raster ReadGeoTiff(const std::string& path, std::string* crs_wkt) { return Gdal().ReadGeoTiff(path, crs_wkt); }

// A local frame (no CRS) is the common case: it needs no GDAL.
std::string CrsWktOfEpsg(int code) { return code > 0 ? Gdal().CrsWktOfEpsg(code) : ""; }

int EpsgOfCrsWkt(const std::string& wkt) { return wkt.empty() ? 0 : Gdal().EpsgOfCrsWkt(wkt); }

}  // namespace forestinv::io
