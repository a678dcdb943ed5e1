#pragma once
// Stanford PLY point clouds, own code (ascii, binary_little_endian and
// binary_big_endian). Only the vertex element is read: x, y, z and every
// other scalar property, as a field of the same type (char/uchar/short/
// ushort/int/uint/float/double and their int8/.../float64 spellings). List
// properties and other elements (faces) are skipped. CloudCompare names its
// scalar fields "scalar_<name>"; the prefix is dropped so such files give the
// names the pipeline uses ("scalar_intensity" → "intensity").
#include <string>

#include "forestinv/core/point_cloud.hpp"

namespace forestinv::io {

enum class PlyEncoding { kAscii, kBinaryLittleEndian, kBinaryBigEndian };

// Throws Error "<path>: not a PLY file" or "<path>: bad PLY header line N: ..."
// or naming the path when the data ends early.
PointCloud ReadPly(const std::string& path);

// One vertex element: x, y, z as float, or double when float would lose
// millimetres (NeedsFloat64Coordinates), then every field with its type.
void WritePly(const std::string& path, const PointCloud& cloud,
              PlyEncoding encoding = PlyEncoding::kBinaryLittleEndian);

}  // namespace forestinv::io
