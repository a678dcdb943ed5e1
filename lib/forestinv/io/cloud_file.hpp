#pragma once
// Point-cloud files (maps, single scans) by extension: .las, .pcd, .ply. The
// extension picks the codec and the first bytes are checked against it, so a
// mislabelled file fails with an error that says what it really is.
#include <string>

#include "forestinv/core/point_cloud.hpp"

namespace forestinv::io {

// True when the extension is .las, .pcd or .ply (any case); does not open the file.
bool IsPointCloudFile(const std::string& path);

// Reads the whole file. Points come back as stored (NaN included). Throws Error
// "<path>: no such file", or naming the path and the problem.
PointCloud ReadPointCloud(const std::string& path);

// Writes every field of `cloud` with its type (see WriteLas/WritePcd/WritePly).
void WritePointCloud(const std::string& path, const PointCloud& cloud);

// --- Helpers shared by the LAS, PCD and PLY codecs ---------------------------

// One value of `type` stored little-endian at `src`.
double LoadValue(FieldType type, const char* src);
// Stores `value` as `type` little-endian at `dst`. Integers are rounded and
// clamped to the type's range and NaN becomes 0, so a float field written as
// an integer never wraps around.
void StoreValue(FieldType type, double value, char* dst);

// Whether float32 coordinates would lose more than about a millimetre: float32
// has a 24-bit mantissa, so beyond 1e4 m (georeferenced maps, UTM eastings)
// the PCD and PLY writers store x, y, z as float64 instead.
bool NeedsFloat64Coordinates(const PointCloud& cloud);

}  // namespace forestinv::io
