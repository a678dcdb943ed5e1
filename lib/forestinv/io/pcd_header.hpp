#pragma once
// The header of a PCD file (PCL's format, v0.7), read and checked against the
// file's size before any point is: the binary reader (pcd_binary.cpp) works
// from it, and ascii and binary_compressed files reach PCL's reader only once
// it holds together, because PCL trusts what a header says (an empty file
// crashes pcl::PCDReader, a count larger than the data makes it read past it).
#include <cstdint>
#include <string>
#include <vector>

namespace forestinv::io {

struct PcdHeaderField {
  std::string name;
  char type = 'F';  // F, U or I
  int size = 4;     // bytes: 1, 2, 4 or 8
  int count = 1;    // elements
  size_t offset = 0;  // bytes from the start of a point (binary layout)
};

struct PcdHeader {
  std::vector<PcdHeaderField> fields;
  uint64_t width = 0, height = 1, points = 0;
  uint64_t stride = 0;        // bytes per point
  std::string data;           // "ascii", "binary" or "binary_compressed"
  uint64_t data_start = 0;    // file offset of the first byte after the DATA line
  uint64_t file_size = 0;
};

// Throws Error "<path>: not a PCD file (...)" when there is no header (no
// DATA line), "<path>: bad PCD header: ..." when its lines contradict each
// other, and "<path>: truncated PCD: ..." when the data cannot hold POINTS
// points.
PcdHeader ReadPcdHeader(const std::string& path);

}  // namespace forestinv::io
