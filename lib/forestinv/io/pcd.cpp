#include "forestinv/io/pcd.hpp"

#include <algorithm>
#include <cctype>
#include <cstring>
#include <filesystem>
#include <fstream>

#include "forestinv/core/error.hpp"
#include "forestinv/core/plugin.hpp"
#include "forestinv/io/cloud_file.hpp"
#include "forestinv/io/pcd_binary.hpp"
#include "forestinv/io/pcl_backend.hpp"

namespace forestinv::io {
namespace {

constexpr size_t kBlockBytes = size_t{4} << 20;

// PointCloud type of a PCL datatype; 64-bit integers have no exact one
// (float64, of the same size).
bool FieldTypeOfPcl(uint8_t datatype, FieldType* type) {
  using T = PcdDatatype;
  switch (T(datatype)) {
    case T::kBool:
    case T::kUInt8: *type = FieldType::kUInt8; return true;
    case T::kInt8: *type = FieldType::kInt8; return true;
    case T::kInt16: *type = FieldType::kInt16; return true;
    case T::kUInt16: *type = FieldType::kUInt16; return true;
    case T::kInt32: *type = FieldType::kInt32; return true;
    case T::kUInt32: *type = FieldType::kUInt32; return true;
    case T::kFloat32: *type = FieldType::kFloat32; return true;
    case T::kFloat64:
    case T::kInt64:
    case T::kUInt64: *type = FieldType::kFloat64; return true;
  }
  return false;
}

double LoadPcl(uint8_t datatype, const uint8_t* p) {
  const char* c = reinterpret_cast<const char*>(p);
  if (PcdDatatype(datatype) == PcdDatatype::kInt64) {
    int64_t v;
    std::memcpy(&v, c, sizeof v);
    return double(v);
  }
  if (PcdDatatype(datatype) == PcdDatatype::kUInt64) {
    uint64_t v;
    std::memcpy(&v, c, sizeof v);
    return double(v);
  }
  FieldType type = FieldType::kFloat64;
  FieldTypeOfPcl(datatype, &type);
  return LoadValue(type, c);
}

// One column of the PCD in the PointCloud: where it is read from and what it fills.
struct Column {
  uint32_t offset = 0;
  uint8_t datatype = 0;
  int axis = -1;                 // 0–2 for x/y/z
  std::vector<std::pair<size_t, int>> channels;  // packed rgb(a): (field index, bit shift)
  size_t field = 0;              // otherwise: index in cloud.fields()
};

char PcdTypeLetter(FieldType type) {
  switch (type) {
    case FieldType::kInt8:
    case FieldType::kInt16:
    case FieldType::kInt32: return 'I';
    case FieldType::kUInt8:
    case FieldType::kUInt16:
    case FieldType::kUInt32: return 'U';
    case FieldType::kFloat32:
    case FieldType::kFloat64: return 'F';
  }
  return 'F';
}

}  // namespace

const PclBackend& Pcl() {
  static LazyPlugin<PclBackend> plugin(kPclPluginFile, kPclBackendEntry, kPclBackendAbi, "ascii and compressed PCD files (PCL's reader)");
  return plugin.Get();
}

PointCloud ReadPcd(const std::string& path) {
  if (!std::filesystem::is_regular_file(path)) throw Error(path + ": no such file");
  PointCloud fast;
  if (ReadBinaryPcd(path, &fast)) return fast;
  // The VIEWPOINT (origin, orientation) is not applied, as in PCL itself: the
  // points are taken as stored.
  const PcdBlob blob = Pcl().ReadPcd(path);
  if (blob.data.size() < size_t(blob.row_step) * blob.height ||
      size_t(blob.point_step) * blob.width > blob.row_step) {
    throw Error(path + ": PCD data shorter than its header says (" + std::to_string(blob.data.size()) + " bytes)");
  }

  PointCloud cloud;
  const size_t width = blob.width, height = blob.height;
  cloud.xyz.resize(width * height);
  std::vector<Column> columns;
  bool has_axis[3] = {false, false, false};
  auto add_field = [&](const std::string& name, FieldType type) {
    cloud.AddField(name, type);
    return cloud.fields().size() - 1;
  };
  for (const PcdBlob::Field& f : blob.fields) {
    if (f.name.empty() || f.name == "_") continue;
    FieldType type;
    if (!FieldTypeOfPcl(f.datatype, &type)) {
      throw Error(path + ": PCD field '" + f.name + "' has unknown datatype " + std::to_string(f.datatype));
    }
    const uint32_t count = std::max<uint32_t>(1, f.count);
    const uint32_t size = uint32_t(FieldTypeSize(type));  // 64-bit integers: 8, as float64
    Column c;
    c.offset = f.offset;
    c.datatype = f.datatype;
    if ((f.name == "x" || f.name == "y" || f.name == "z") && count == 1) {
      c.axis = f.name[0] - 'x';
      has_axis[c.axis] = true;
      columns.push_back(c);
    } else if ((f.name == "rgb" || f.name == "rgba") && size == 4 && count == 1) {
      // PCL packs colour as 0xAARRGGBB in the bits of a float (or uint32).
      c.channels = {{add_field("red", FieldType::kUInt8), 16},
                    {add_field("green", FieldType::kUInt8), 8},
                    {add_field("blue", FieldType::kUInt8), 0}};
      if (f.name == "rgba") c.channels.push_back({add_field("alpha", FieldType::kUInt8), 24});
      columns.push_back(c);
    } else {
      for (uint32_t k = 0; k < count; ++k) {
        const std::string name = count > 1 ? f.name + "[" + std::to_string(k) + "]" : f.name;
        if (cloud.HasField(name)) continue;
        c.offset = f.offset + k * size;
        c.field = add_field(name, type);
        columns.push_back(c);
      }
    }
  }
  if (!has_axis[0] || !has_axis[1] || !has_axis[2]) throw Error(path + ": PCD file lacks an x, y or z field");
  std::vector<double*> values;
  for (const PointField& f : cloud.fields()) values.push_back(cloud.FindField(f.name)->values.data());

  for (size_t row = 0; row < height; ++row) {
    for (size_t col = 0; col < width; ++col) {
      const size_t i = row * width + col;
      const uint8_t* point = blob.data.data() + row * blob.row_step + col * blob.point_step;
      for (const Column& c : columns) {
        if (c.axis >= 0) {
          cloud.xyz[i][c.axis] = LoadPcl(c.datatype, point + c.offset);
        } else if (!c.channels.empty()) {
          uint32_t packed;
          std::memcpy(&packed, point + c.offset, sizeof packed);
          for (const auto& [field, shift] : c.channels) values[field][i] = (packed >> shift) & 0xFF;
        } else {
          values[c.field][i] = LoadPcl(c.datatype, point + c.offset);
        }
      }
    }
  }
  return cloud;
}

void WritePcd(const std::string& path, const PointCloud& cloud) {
  cloud.CheckConsistent();
  const FieldType xyz_type = NeedsFloat64Coordinates(cloud) ? FieldType::kFloat64 : FieldType::kFloat32;
  const PointField* rgb[3] = {cloud.FindField("red"), cloud.FindField("green"), cloud.FindField("blue")};
  const bool pack_rgb = std::all_of(std::begin(rgb), std::end(rgb),
                                    [](const PointField* f) { return f != nullptr && f->type == FieldType::kUInt8; });

  std::vector<const PointField*> plain;
  std::string names = "x y z", sizes, types, counts = "1 1 1";
  for (int a = 0; a < 3; ++a) {
    sizes += std::to_string(FieldTypeSize(xyz_type)) + (a < 2 ? " " : "");
    types += std::string(1, PcdTypeLetter(xyz_type)) + (a < 2 ? " " : "");
  }
  size_t row_bytes = 3 * size_t(FieldTypeSize(xyz_type));
  auto add_column = [&](const std::string& name, FieldType type) {
    if (std::any_of(name.begin(), name.end(), [](unsigned char ch) { return std::isspace(ch); }) || name.empty()) {
      throw Error(path + ": field name '" + name + "' cannot be a PCD field name");
    }
    names += " " + name;
    sizes += " " + std::to_string(FieldTypeSize(type));
    types += std::string(" ") + PcdTypeLetter(type);
    counts += " 1";
    row_bytes += size_t(FieldTypeSize(type));
  };
  for (const PointField& f : cloud.fields()) {
    if (pack_rgb && (&f == rgb[0] || &f == rgb[1] || &f == rgb[2])) continue;
    plain.push_back(&f);
    add_column(f.name, f.type);
  }
  if (pack_rgb) add_column("rgb", FieldType::kFloat32);

  const std::string n = std::to_string(cloud.size());
  const std::string header = "# .PCD v0.7 - Point Cloud Data file format\nVERSION 0.7\nFIELDS " + names +
                             "\nSIZE " + sizes + "\nTYPE " + types + "\nCOUNT " + counts + "\nWIDTH " + n +
                             "\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS " + n + "\nDATA binary\n";
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  if (!out) throw Error(path + ": cannot open for writing");
  out << header;
  const size_t block_points = std::max<size_t>(1, kBlockBytes / row_bytes);
  std::vector<char> block(std::min(cloud.size(), block_points) * row_bytes);
  for (size_t first = 0; first < cloud.size(); first += block_points) {
    const size_t count = std::min(block_points, cloud.size() - first);
    char* p = block.data();
    for (size_t i = first; i < first + count; ++i) {
      for (int a = 0; a < 3; ++a, p += FieldTypeSize(xyz_type)) StoreValue(xyz_type, cloud.xyz[i][a], p);
      for (const PointField* f : plain) {
        StoreValue(f->type, f->values[i], p);
        p += FieldTypeSize(f->type);
      }
      if (pack_rgb) {
        // Alpha 255, as PCL's PointXYZRGB writes it.
        uint32_t packed = 0xFF000000u;
        for (int c = 0; c < 3; ++c) {
          char byte;
          StoreValue(FieldType::kUInt8, rgb[c]->values[i], &byte);
          packed |= uint32_t(uint8_t(byte)) << (16 - 8 * c);
        }
        std::memcpy(p, &packed, sizeof packed);
        p += sizeof packed;
      }
    }
    out.write(block.data(), std::streamsize(count * row_bytes));
  }
  out.close();
  if (!out) throw Error(path + ": write failed (disk full or removed?)");
}

}  // namespace forestinv::io
