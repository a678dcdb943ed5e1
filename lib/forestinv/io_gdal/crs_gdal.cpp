#include "forestinv/io_gdal/gdal_impl.hpp"

#include <ogr_spatialref.h>

#include <cstdlib>

namespace forestinv::io::gdal {

std::string CrsWktOfEpsg(int code) {
  Initialise();
  OGRSpatialReference srs;
  if (srs.importFromEPSG(code) != OGRERR_NONE) return "";
  char* text = nullptr;
  if (srs.exportToWkt(&text) != OGRERR_NONE || text == nullptr) {
    CPLFree(text);
    return "";
  }
  std::string wkt(text);
  CPLFree(text);
  return wkt;
}

int EpsgOfCrsWkt(const std::string& wkt) {
  Initialise();
  OGRSpatialReference srs;
  if (srs.importFromWkt(wkt.c_str()) != OGRERR_NONE) return 0;
  const char* key = srs.IsProjected() ? "PROJCS" : srs.IsGeographic() ? "GEOGCS" : nullptr;
  const char* name = srs.GetAuthorityName(key);
  const char* code = srs.GetAuthorityCode(key);
  if ((name == nullptr || code == nullptr) && srs.AutoIdentifyEPSG() == OGRERR_NONE) {
    name = srs.GetAuthorityName(key);
    code = srs.GetAuthorityCode(key);
  }
  if (name == nullptr || code == nullptr || std::string(name) != "EPSG") return 0;
  return std::atoi(code);
}

}  // namespace forestinv::io::gdal
