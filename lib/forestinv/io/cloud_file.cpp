#include "forestinv/io/cloud_file.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>

#include "forestinv/core/error.hpp"
#include "forestinv/io/las.hpp"
#include "forestinv/io/pcd.hpp"
#include "forestinv/io/ply.hpp"

namespace forestinv::io {
namespace {

static_assert(__BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__, "LoadValue/StoreValue assume a little-endian host");

template <class T>
T Get(const char* p) {
  T v;
  std::memcpy(&v, p, sizeof(T));
  return v;
}

template <class T>
void PutRoundedInt(double value, char* dst) {
  T v = 0;
  if (!std::isnan(value)) {
    const double lo = double(std::numeric_limits<T>::lowest());
    const double hi = double(std::numeric_limits<T>::max());
    v = T(std::clamp(std::nearbyint(value), lo, hi));
  }
  std::memcpy(dst, &v, sizeof(T));
}

std::string LowerExtension(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return char(std::tolower(c)); });
  return ext;
}

// What the first bytes say the file is: "LAS", "PCD", "PLY", or "".
std::string SniffFormat(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  char head[256] = {};
  in.read(head, sizeof(head));
  const std::string s(head, size_t(in.gcount()));
  if (s.rfind("LASF", 0) == 0) return "LAS";
  if (s.rfind("ply\n", 0) == 0 || s.rfind("ply\r\n", 0) == 0) return "PLY";
  // A PCD header is keyword lines (VERSION, FIELDS, ...) after optional '#' comments.
  size_t pos = 0;
  while (pos < s.size() && s[pos] == '#') {
    const size_t eol = s.find('\n', pos);
    if (eol == std::string::npos) return "";
    pos = eol + 1;
  }
  if (s.compare(pos, 7, "VERSION") == 0 || s.compare(pos, 6, "FIELDS") == 0) return "PCD";
  return "";
}

// Throws unless the content matches what the extension promises.
void CheckContent(const std::string& path, const std::string& expected) {
  const std::string found = SniffFormat(path);
  if (found == expected) return;
  throw Error(path + ": named like a " + expected + " file but " +
              (found.empty() ? std::string("its content is not a known point-cloud format")
                             : "its content is a " + found + " file"));
}

}  // namespace

double LoadValue(FieldType type, const char* src) {
  switch (type) {
    case FieldType::kUInt8: return Get<uint8_t>(src);
    case FieldType::kInt8: return Get<int8_t>(src);
    case FieldType::kUInt16: return Get<uint16_t>(src);
    case FieldType::kInt16: return Get<int16_t>(src);
    case FieldType::kUInt32: return Get<uint32_t>(src);
    case FieldType::kInt32: return Get<int32_t>(src);
    case FieldType::kFloat32: return Get<float>(src);
    case FieldType::kFloat64: return Get<double>(src);
  }
  return 0.0;
}

void StoreValue(FieldType type, double value, char* dst) {
  switch (type) {
    case FieldType::kUInt8: PutRoundedInt<uint8_t>(value, dst); return;
    case FieldType::kInt8: PutRoundedInt<int8_t>(value, dst); return;
    case FieldType::kUInt16: PutRoundedInt<uint16_t>(value, dst); return;
    case FieldType::kInt16: PutRoundedInt<int16_t>(value, dst); return;
    case FieldType::kUInt32: PutRoundedInt<uint32_t>(value, dst); return;
    case FieldType::kInt32: PutRoundedInt<int32_t>(value, dst); return;
    case FieldType::kFloat32: {
      const float f = float(value);
      std::memcpy(dst, &f, sizeof f);
      return;
    }
    case FieldType::kFloat64: std::memcpy(dst, &value, sizeof value); return;
  }
}

bool NeedsFloat64Coordinates(const PointCloud& cloud) {
  for (const Eigen::Vector3d& p : cloud.xyz) {
    if (p.cwiseAbs().maxCoeff() >= 1e4) return true;
  }
  return false;
}

bool IsPointCloudFile(const std::string& path) {
  const std::string ext = LowerExtension(path);
  return ext == ".las" || ext == ".pcd" || ext == ".ply";
}

PointCloud ReadPointCloud(const std::string& path) {
  if (!std::filesystem::is_regular_file(path)) throw Error(path + ": no such file");
  const std::string ext = LowerExtension(path);
  if (ext == ".las") {
    CheckContent(path, "LAS");
    return ReadLas(path);
  }
  if (ext == ".pcd") {
    CheckContent(path, "PCD");
    return ReadPcd(path);
  }
  if (ext == ".ply") {
    CheckContent(path, "PLY");
    return ReadPly(path);
  }
  if (ext == ".laz") throw Error(path + ": LAZ is not supported; decompress it first (laszip -i in.laz -o out.las)");
  throw Error(path + ": unknown point-cloud extension '" + ext + "' (expected .las, .pcd or .ply)");
}

void WritePointCloud(const std::string& path, const PointCloud& cloud) {
  const std::string ext = LowerExtension(path);
  if (ext == ".las") return WriteLas(path, cloud);
  if (ext == ".pcd") return WritePcd(path, cloud);
  if (ext == ".ply") return WritePly(path, cloud);
  throw Error(path + ": unknown point-cloud extension '" + ext + "' (expected .las, .pcd or .ply)");
}

}  // namespace forestinv::io
