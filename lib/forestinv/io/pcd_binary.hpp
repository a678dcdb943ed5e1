#pragma once
// A fast reader for uncompressed binary PCD files (what the stages hand each
// other, and most tools write): the header is parsed here and each column is
// converted in parallel straight from the file's bytes, several times faster
// than going through pcl::PCLPointCloud2. ReadPcd falls back to PCL's reader
// for ascii and binary_compressed files.
#include <string>

#include "forestinv/core/point_cloud.hpp"

namespace forestinv::io {

// Reads `path` into `cloud` and returns true when it is a binary PCD this
// reader handles; false (cloud untouched) for any other DATA kind or a header
// it does not understand, so the caller can try PCL. Throws Error naming the
// file when a binary PCD is truncated or lacks x, y or z.
bool ReadBinaryPcd(const std::string& path, PointCloud* cloud);

}  // namespace forestinv::io
