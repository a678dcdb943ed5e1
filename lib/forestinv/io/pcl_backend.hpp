#pragma once
// PCL's half of the io module, behind an interface: pcl::PCDReader, for the
// PCD files (ascii, binary_compressed, unusual layouts) that the own binary
// reader (pcd_binary.hpp) leaves to it. pcl_io links ~70 libraries that every
// process would load at start-up (~30 ms), so lib/forestinv/io_pcl/ is built as
// the plugin libforestinv_pcl.so, loaded the first time such a file is read
// (core/plugin.hpp). Callers use pcd.hpp, not this.
#include <cstdint>
#include <string>
#include <vector>

namespace forestinv::io {

// pcl::PCLPointField's datatype codes (the plugin checks they agree).
enum class PcdDatatype : uint8_t {
  kInt8 = 1, kUInt8 = 2, kInt16 = 3, kUInt16 = 4, kInt32 = 5, kUInt32 = 6,
  kFloat32 = 7, kFloat64 = 8, kInt64 = 9, kUInt64 = 10, kBool = 11,
};

// A pcl::PCLPointCloud2 as read: rows of `point_step`-byte points, `row_step`
// bytes per row. Datatypes are as stored: possibly none of the above.
struct PcdBlob {
  struct Field {
    std::string name;
    uint8_t datatype = 0;
    uint32_t offset = 0;
    uint32_t count = 1;
  };
  std::vector<Field> fields;
  uint32_t width = 0, height = 0, point_step = 0, row_step = 0;
  std::vector<uint8_t> data;
};

class PclBackend {
 public:
  virtual ~PclBackend() = default;
  // Throws Error naming the path when PCL cannot read it. The VIEWPOINT is not
  // returned (not applied, as in PCL itself).
  virtual PcdBlob ReadPcd(const std::string& path) const = 0;
};

// Bumped whenever PclBackend (or PcdBlob) changes, so a stale plugin is refused.
inline constexpr int kPclBackendAbi = 1;
inline constexpr const char* kPclBackendEntry = "forestinv_pcl_backend";
inline constexpr const char* kPclPluginFile = "libforestinv_pcl.so";

// Loads the plugin once; throws Error (see LoadPlugin) when it cannot.
const PclBackend& Pcl();

}  // namespace forestinv::io
