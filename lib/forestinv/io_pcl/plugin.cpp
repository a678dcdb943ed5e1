// libforestinv_pcl.so: pcl::PCDReader behind io/pcl_backend.hpp, and the one
// symbol the plugin exports.
#include <pcl/PCLPointCloud2.h>
#include <pcl/console/print.h>
#include <pcl/io/pcd_io.h>

#include <exception>
#include <utility>

#include "forestinv/core/plugin.hpp"
#include "forestinv/core/error.hpp"
#include "forestinv/io/pcl_backend.hpp"

namespace forestinv::io {
namespace {

using T = pcl::PCLPointField;
static_assert(uint8_t(PcdDatatype::kInt8) == T::INT8 && uint8_t(PcdDatatype::kUInt8) == T::UINT8 &&
              uint8_t(PcdDatatype::kInt16) == T::INT16 && uint8_t(PcdDatatype::kUInt16) == T::UINT16 &&
              uint8_t(PcdDatatype::kInt32) == T::INT32 && uint8_t(PcdDatatype::kUInt32) == T::UINT32 &&
              uint8_t(PcdDatatype::kFloat32) == T::FLOAT32 && uint8_t(PcdDatatype::kFloat64) == T::FLOAT64 &&
              uint8_t(PcdDatatype::kInt64) == T::INT64 && uint8_t(PcdDatatype::kUInt64) == T::UINT64 &&
              uint8_t(PcdDatatype::kBool) == T::BOOL,
              "PcdDatatype must mirror pcl::PCLPointField's codes");

class PclLibraryBackend final : public PclBackend {
 public:
  PcdBlob ReadPcd(const std::string& path) const override {
    pcl::PCLPointCloud2 blob;
    Eigen::Vector4f origin;
    Eigen::Quaternionf orientation;
    int version = 0;
    pcl::PCDReader reader;
    // PCL prints its own complaints; the Error below is the one line a user sees.
    pcl::console::setVerbosityLevel(pcl::console::L_ALWAYS);
    int rc = -1;
    try {
      rc = reader.read(path, blob, origin, orientation, version);
    } catch (const std::exception& e) {
      // Its header parser throws on some damage (std::out_of_range from at()).
      throw Error(path + ": not a readable PCD file (PCL's reader failed: " + e.what() + ")");
    }
    if (rc < 0) throw Error(path + ": not a readable PCD file (PCL's reader failed on its data)");
    PcdBlob out;
    for (const pcl::PCLPointField& f : blob.fields) out.fields.push_back({f.name, f.datatype, f.offset, f.count});
    out.width = blob.width;
    out.height = blob.height;
    out.point_step = blob.point_step;
    out.row_step = blob.row_step;
    out.data = std::move(blob.data);
    return out;
  }
};

}  // namespace
}  // namespace forestinv::io

extern "C" __attribute__((visibility("default"))) const void* forestinv_pcl_backend(int abi) {
  using namespace forestinv::io;
  return forestinv::PluginBackend<PclBackend, PclLibraryBackend>(abi, kPclBackendAbi);
}
