#pragma once
// Internal to the LAS codec (las_*.cpp); the public API is las.hpp. The LAS
// 1.0–1.4 public header block and its (E)VLRs, read and checked against the
// file's size before any point is touched, so a damaged file fails with the
// field that is wrong rather than with garbage points.
#include <cstdint>
#include <fstream>
#include <string>
#include <vector>

#include "forestinv/io/las.hpp"
#include "forestinv/io/las_extra_bytes.hpp"
#include "forestinv/io/las_format.hpp"

namespace forestinv::io::las {

struct ParsedHeader {
  LasHeader header;
  uint64_t point_offset = 0;
  RecordLayout layout;
  std::vector<ExtraField> extras;
};

// The coordinate system of a GeoKeyDirectory record (GeoTIFF keys, uint16
// values): its projected (3072) or else geographic (2048) EPSG code as WKT;
// empty when it names neither or GDAL does not know the code.
std::string CrsFromGeoKeys(const char* data, size_t size);

// Throws Error "<path>: no such file" or "<path>: cannot open for reading".
std::ifstream OpenForReading(const std::string& path);

// Reads the header, the VLRs and (LAS 1.4) the EVLRs from `in`, opened on
// `path`. Throws Error as ReadLasHeader documents.
ParsedHeader ParseHeader(const std::string& path, std::ifstream& in);

}  // namespace forestinv::io::las
