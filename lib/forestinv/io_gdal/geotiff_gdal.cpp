#include "forestinv/io_gdal/gdal_impl.hpp"

#include <gdal_priv.h>

#include <cmath>
#include <memory>
#include <mutex>

#include "forestinv/core/error.hpp"

namespace forestinv::io::gdal {

void Initialise() {
  static std::once_flag once;
  std::call_once(once, [] {
    GDALAllRegister();
    // GDAL prints each error itself ("ERROR 1: ..."); the Error thrown with
    // CPLGetLastErrorMsg() is the one line a user sees.
    CPLSetErrorHandler(CPLQuietErrorHandler);
  });
}

namespace {

struct DatasetCloser {
  void operator()(GDALDataset* d) const { GDALClose(d); }
};
using DatasetPtr = std::unique_ptr<GDALDataset, DatasetCloser>;

}  // namespace

void WriteGeoTiff(const std::string& path, const Raster& raster, const std::string& crs_wkt) {
  Initialise();
  if (raster.width <= 0 || raster.height <= 0) throw Error(path + ": cannot write an empty raster");
  GDALDriver* driver = GetGDALDriverManager()->GetDriverByName("GTiff");
  if (driver == nullptr) throw Error(path + ": GDAL has no GTiff driver");
  char** create_options = nullptr;
  create_options = CSLSetNameValue(create_options, "COMPRESS", "DEFLATE");
  create_options = CSLSetNameValue(create_options, "PREDICTOR", "3");  // floating-point predictor
  DatasetPtr ds(driver->Create(path.c_str(), raster.width, raster.height, 1, GDT_Float32, create_options));
  CSLDestroy(create_options);
  if (!ds) throw Error(path + ": cannot create GeoTIFF (" + CPLGetLastErrorMsg() + ")");
  double transform[6] = {raster.origin_x_m, raster.cell_size_m, 0, raster.origin_y_m, 0, -raster.cell_size_m};
  ds->SetGeoTransform(transform);
  if (!crs_wkt.empty()) ds->SetProjection(crs_wkt.c_str());
  GDALRasterBand* band = ds->GetRasterBand(1);
  band->SetNoDataValue(raster.nodata);
  const CPLErr err = band->RasterIO(GF_Write, 0, 0, raster.width, raster.height,
                                    const_cast<float*>(raster.values.data()), raster.width,
                                    raster.height, GDT_Float32, 0, 0);
  if (err != CE_None) throw Error(path + ": GeoTIFF write failed (" + CPLGetLastErrorMsg() + ")");
}

Raster ReadGeoTiff(const std::string& path, std::string* crs_wkt) {
  Initialise();
  DatasetPtr ds(static_cast<GDALDataset*>(GDALOpen(path.c_str(), GA_ReadOnly)));
  if (!ds) throw Error(path + ": cannot open as a raster (" + CPLGetLastErrorMsg() + ")");
  double t[6];
  if (ds->GetGeoTransform(t) != CE_None) throw Error(path + ": raster has no geotransform");
  if (t[2] != 0 || t[4] != 0 || std::abs(t[1] + t[5]) > 1e-9 * std::abs(t[1])) {
    throw Error(path + ": only north-up rasters with square cells are supported");
  }
  Raster r(ds->GetRasterXSize(), ds->GetRasterYSize(), t[0], t[3], t[1], 0.0f);
  GDALRasterBand* band = ds->GetRasterBand(1);
  int has_nodata = 0;
  const double nodata = band->GetNoDataValue(&has_nodata);
  if (has_nodata) r.nodata = static_cast<float>(nodata);
  if (band->RasterIO(GF_Read, 0, 0, r.width, r.height, r.values.data(), r.width, r.height,
                     GDT_Float32, 0, 0) != CE_None) {
    throw Error(path + ": raster read failed (" + CPLGetLastErrorMsg() + ")");
  }
  if (crs_wkt != nullptr) {
    const char* wkt = ds->GetProjectionRef();
    *crs_wkt = wkt != nullptr ? wkt : "";
  }
  return r;
}

}  // namespace forestinv::io::gdal
