#pragma once
// A fast reader for uncompressed binary PCD files (what the stages hand each
// other, and most tools write): the header is parsed here and each column is
// converted in parallel straight from the file's bytes, several times faster
// than going through pcl::PCLPointCloud2. ReadPcd falls back to PCL's reader
// for ascii and binary_compressed files.
#include <string>

#include "forestinv/core/point_cloud.hpp"

namespace forestinv::io {

// Reads `path` into `cloud` and returns true when it is a binary PCD; false
// (cloud untouched) for ascii and binary_compressed, whose header has then
// been checked (ReadPcdHeader) for PCL to read the data. Throws Error naming
// the file when the header is damaged, the data cut short, or x, y or z
// missing.
bool ReadBinaryPcd(const std::string& path, PointCloud* cloud);

}  // namespace forestinv::io
