#pragma once
// PCL's PCD point clouds. Binary files are read by own code (pcd_binary.hpp);
// others (ascii, binary_compressed) through pcl::PCDReader, in the plugin
// libforestinv_pcl.so (pcl_backend.hpp). Writing is binary, own code.
#include <string>

#include "forestinv/core/point_cloud.hpp"

namespace forestinv::io {

// x, y, z (float or double) are required; every other field keeps its type
// (64-bit integers become float64). A packed "rgb"/"rgba" field is unpacked
// into uint8 red, green, blue (and alpha for rgba); a field with COUNT > 1
// becomes name[0], name[1], ...; PCL's "_" padding fields are skipped.
// Organized clouds are flattened row by row; NaN points are kept.
PointCloud ReadPcd(const std::string& path);

// Binary PCD v0.7 with every field and its type; x, y, z as float, or double
// when float would lose millimetres (NeedsFloat64Coordinates). uint8 red,
// green and blue are packed into PCL's "rgb" float so PCL tools show colour.
void WritePcd(const std::string& path, const PointCloud& cloud);

}  // namespace forestinv::io
