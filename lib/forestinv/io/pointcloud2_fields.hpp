#pragma once
// Internal to the PointCloud2 decoder (pointcloud2_decode.cpp and
// point_time_detect.cpp): looking fields up by name in a RawPointCloud2.
#include <string>

#include "forestinv/io/pointcloud2_decode.hpp"

namespace forestinv::io {

// The field called `name`, or nullptr.
inline const RawPointField* FindRawField(const RawPointCloud2& cloud, const std::string& name) {
  for (const auto& f : cloud.fields) {
    if (f.name == name) return &f;
  }
  return nullptr;
}

// "x, y, z, intensity" ("none" without fields), for error messages.
inline std::string RawFieldNames(const RawPointCloud2& cloud) {
  std::string s;
  for (const auto& f : cloud.fields) s += (s.empty() ? "" : ", ") + f.name;
  return s.empty() ? "none" : s;
}

}  // namespace forestinv::io
