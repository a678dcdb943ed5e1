#pragma once
// ASPRS LAS 1.2–1.4 reading (point formats 0–10) and LAS 1.4 writing, own
// code following the ASPRS LAS 1.4 R15 specification. Coordinates become
// doubles (scale and offset applied); the attributes the pipeline uses become
// named fields: intensity, return_number, number_of_returns, classification,
// gps_time (float64), red/green/blue (uint16), nir (formats 8 and 10), and
// every Extra Bytes field the file describes, under its own name and type.
// Not read: user data, scan angle, point source id, flags, waveforms.
#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "forestinv/core/point_cloud.hpp"

namespace forestinv::io {

// What a LAS header says, for checking a file against its content.
struct LasHeader {
  int version_major = 1;
  int version_minor = 4;
  int point_format = 6;
  int record_length = 0;  // bytes per point record, extra bytes included
  uint64_t point_count = 0;
  Eigen::Vector3d scale = Eigen::Vector3d::Constant(0.001);
  Eigen::Vector3d offset = Eigen::Vector3d::Zero();
  Eigen::Vector3d min_xyz = Eigen::Vector3d::Zero();  // bounds as the header states them
  Eigen::Vector3d max_xyz = Eigen::Vector3d::Zero();
  std::vector<std::string> extra_fields;  // fields described by the Extra Bytes VLR, in order
  // The coordinate system as OGC WKT: the OGC WKT (E)VLR, else the EPSG code of
  // the GeoTIFF keys (LAS 1.2/1.3) turned into WKT; empty for a local frame.
  std::string crs_wkt;
};

// Reads and checks the header and VLRs only. Throws Error "<path>: not a LAS
// file (...)" or "<path>: bad LAS header: ..." (sizes that contradict the file).
LasHeader ReadLasHeader(const std::string& path);

// Reads every point; `header` (optional) receives the header.
PointCloud ReadLas(const std::string& path, LasHeader* header = nullptr);

// Writes LAS 1.4, point format 6 (7 when the cloud has red, green or blue),
// with a 0.001 m scale and an offset at the floor of the minimum. Standard
// names map to LAS attributes (intensity, classification, gps_time,
// return_number, number_of_returns, red, green, blue); every other field is
// written as an Extra Bytes field with its own type, so it survives a round
// trip. Throws Error naming the path when the cloud cannot be stored (extent
// beyond the int32 range at 0.001 m, non-finite coordinates, names over 32
// characters). A non-empty `crs_wkt` is written as the OGC WKT VLR.
void WriteLas(const std::string& path, const PointCloud& cloud, const std::string& crs_wkt = "");

}  // namespace forestinv::io
