#pragma once
// Coordinate reference systems as OGC WKT strings (GDAL/OGR underneath): what
// a georeferenced map carries from its LAS file to the DEM GeoTIFF, the LAS
// outputs and trees.geojson. An empty string is a local, unreferenced frame.
#include <string>

namespace forestinv::io {

// WKT of an EPSG code; empty when GDAL does not know the code.
std::string CrsWktOfEpsg(int code);

// The EPSG code a WKT names (its authority, or GDAL's identification of it);
// 0 when it names none or `wkt` is empty or unreadable.
int EpsgOfCrsWkt(const std::string& wkt);

}  // namespace forestinv::io
