#include "forestinv/io/pcd_binary.hpp"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cstring>
#include <fstream>
#include <vector>

#include "forestinv/core/error.hpp"
#include "forestinv/io/cloud_file.hpp"
#include "forestinv/io/pcd_header.hpp"

namespace forestinv::io {
namespace {

constexpr size_t kGrain = 1 << 14;
constexpr size_t kBlockBytes = size_t{8} << 20;

using HeaderField = PcdHeaderField;

// The storage type of a PCD (TYPE, SIZE) pair; 64-bit integers become float64.
bool FieldTypeOf(char type, int size, FieldType* out) {
  if (type == 'F' && size == 4) *out = FieldType::kFloat32;
  else if (type == 'F' && size == 8) *out = FieldType::kFloat64;
  else if (type == 'U' && size == 1) *out = FieldType::kUInt8;
  else if (type == 'U' && size == 2) *out = FieldType::kUInt16;
  else if (type == 'U' && size == 4) *out = FieldType::kUInt32;
  else if (type == 'I' && size == 1) *out = FieldType::kInt8;
  else if (type == 'I' && size == 2) *out = FieldType::kInt16;
  else if (type == 'I' && size == 4) *out = FieldType::kInt32;
  else if ((type == 'U' || type == 'I') && size == 8) *out = FieldType::kFloat64;
  else return false;
  return true;
}

template <class T>
void Convert(const char* data, size_t stride, size_t offset, size_t n, double* out) {
  tbb::parallel_for(tbb::blocked_range<size_t>(0, n, kGrain), [&](const tbb::blocked_range<size_t>& r) {
    for (size_t i = r.begin(); i != r.end(); ++i) {
      T v;
      std::memcpy(&v, data + i * stride + offset, sizeof v);
      out[i] = static_cast<double>(v);
    }
  });
}

void ConvertColumn(const HeaderField& f, size_t offset, const char* data, size_t stride, size_t n, double* out) {
  switch (f.type) {
    case 'F':
      if (f.size == 4) return Convert<float>(data, stride, offset, n, out);
      return Convert<double>(data, stride, offset, n, out);
    case 'U':
      if (f.size == 1) return Convert<uint8_t>(data, stride, offset, n, out);
      if (f.size == 2) return Convert<uint16_t>(data, stride, offset, n, out);
      if (f.size == 4) return Convert<uint32_t>(data, stride, offset, n, out);
      return Convert<uint64_t>(data, stride, offset, n, out);
    default:
      if (f.size == 1) return Convert<int8_t>(data, stride, offset, n, out);
      if (f.size == 2) return Convert<int16_t>(data, stride, offset, n, out);
      if (f.size == 4) return Convert<int32_t>(data, stride, offset, n, out);
      return Convert<int64_t>(data, stride, offset, n, out);
  }
}

}  // namespace

bool ReadBinaryPcd(const std::string& path, PointCloud* cloud) {
  const PcdHeader header = ReadPcdHeader(path);
  if (header.data != "binary") return false;
  for (const HeaderField& f : header.fields) {
    FieldType t;
    if (!FieldTypeOf(f.type, f.size, &t)) {
      throw Error(path + ": bad PCD header: TYPE " + f.type + " SIZE " + std::to_string(f.size) + " of " + f.name);
    }
  }
  const std::vector<HeaderField>& fields = header.fields;
  const size_t points = header.points, stride = header.stride;
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(path + ": cannot open for reading");
  const std::streamoff data_start = std::streamoff(header.data_start);
  // Columns first, then the data block by block: the file's bytes never sit
  // in memory whole next to the cloud they become.
  PointCloud out;
  out.xyz.resize(points);
  struct Target {
    const HeaderField* field = nullptr;
    size_t offset = 0;
    double* values = nullptr;  // a plain column, or
    int axis = -1;             // x/y/z, or
    std::vector<std::pair<double*, int>> channels;  // packed colour: (column, bit shift)
  };
  std::vector<Target> targets;
  bool have_axis[3] = {false, false, false};
  for (const HeaderField& f : fields) {
    if (f.name == "_" || f.name.empty()) continue;
    if ((f.name == "x" || f.name == "y" || f.name == "z") && f.count == 1) {
      Target t;
      t.field = &f;
      t.offset = f.offset;
      t.axis = f.name[0] - 'x';
      have_axis[t.axis] = true;
      targets.push_back(t);
    } else if ((f.name == "rgb" || f.name == "rgba") && f.size == 4 && f.count == 1) {
      // PCL packs colour as 0xAARRGGBB in the bits of a float (or uint32).
      Target t;
      t.field = &f;
      t.offset = f.offset;
      t.channels = {{out.AddField("red", FieldType::kUInt8).data(), 16},
                    {out.AddField("green", FieldType::kUInt8).data(), 8},
                    {out.AddField("blue", FieldType::kUInt8).data(), 0}};
      if (f.name == "rgba") t.channels.push_back({out.AddField("alpha", FieldType::kUInt8).data(), 24});
      targets.push_back(t);
    } else {
      FieldType type;
      FieldTypeOf(f.type, f.size, &type);
      for (int k = 0; k < f.count; ++k) {
        const std::string name = f.count > 1 ? f.name + "[" + std::to_string(k) + "]" : f.name;
        if (out.HasField(name)) continue;
        Target t;
        t.field = &f;
        t.offset = f.offset + static_cast<size_t>(k) * f.size;
        t.values = out.AddField(name, type).data();
        targets.push_back(t);
      }
    }
  }
  if (!have_axis[0] || !have_axis[1] || !have_axis[2]) throw Error(path + ": PCD file lacks an x, y or z field");

  in.seekg(data_start);
  const size_t block_points = std::max<size_t>(1, kBlockBytes / std::max<size_t>(1, stride));
  std::vector<char> block(std::min(points, block_points) * stride);
  std::vector<double> axis(std::min(points, block_points));
  for (size_t first = 0; first < points; first += block_points) {
    const size_t n = std::min(block_points, points - first);
    in.read(block.data(), static_cast<std::streamsize>(n * stride));
    if (!in) throw Error(path + ": read failed at point " + std::to_string(first));
    for (const Target& t : targets) {
      if (t.axis >= 0) {
        ConvertColumn(*t.field, t.offset, block.data(), stride, n, axis.data());
        for (size_t i = 0; i < n; ++i) out.xyz[first + i][t.axis] = axis[i];
      } else if (!t.channels.empty()) {
        for (size_t i = 0; i < n; ++i) {
          uint32_t packed;
          std::memcpy(&packed, block.data() + i * stride + t.offset, sizeof packed);
          for (const auto& [values, shift] : t.channels) values[first + i] = (packed >> shift) & 0xFF;
        }
      } else {
        ConvertColumn(*t.field, t.offset, block.data(), stride, n, t.values + first);
      }
    }
  }
  *cloud = std::move(out);
  return true;
}

}  // namespace forestinv::io
