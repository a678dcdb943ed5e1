// The plugin's entry point: the one symbol libforestinv_gdal.so exports.
#include "forestinv/core/plugin.hpp"
#include "forestinv/io/gdal_backend.hpp"
#include "forestinv/io_gdal/gdal_impl.hpp"

namespace forestinv::io {
namespace {

class GdalLibraryBackend final : public GdalBackend {
 public:
  void WriteGeoTiff(const std::string& path, const Raster& raster, const std::string& crs_wkt) const override {
    gdal::WriteGeoTiff(path, raster, crs_wkt);
  }
  Raster ReadGeoTiff(const std::string& path, std::string* crs_wkt) const override {
    return gdal::ReadGeoTiff(path, crs_wkt);
  }
  std::string CrsWktOfEpsg(int code) const override { return gdal::CrsWktOfEpsg(code); }
  int EpsgOfCrsWkt(const std::string& wkt) const override { return gdal::EpsgOfCrsWkt(wkt); }
};

}  // namespace
}  // namespace forestinv::io

extern "C" __attribute__((visibility("default"))) const void* forestinv_gdal_backend(int abi) {
  using namespace forestinv::io;
  return forestinv::PluginBackend<GdalBackend, GdalLibraryBackend>(abi, kGdalBackendAbi);
}
