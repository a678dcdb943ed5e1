#include "forestinv/io/las_extra_bytes.hpp"

#include <cstdint>
#include <cstring>

#include "forestinv/io/cloud_file.hpp"
#include "forestinv/io/las_format.hpp"

namespace forestinv::io::las {
namespace {

constexpr int kLasTypeSize[11] = {0, 1, 1, 2, 2, 4, 4, 8, 8, 4, 8};

FieldType FieldTypeOfLas(int las_type) {
  switch (las_type) {
    case 1: return FieldType::kUInt8;
    case 2: return FieldType::kInt8;
    case 3: return FieldType::kUInt16;
    case 4: return FieldType::kInt16;
    case 5: return FieldType::kUInt32;
    case 6: return FieldType::kInt32;
    case 9: return FieldType::kFloat32;
    default: return FieldType::kFloat64;  // 64-bit integers have no exact PointCloud type
  }
}

int LasTypeOf(FieldType type) {
  switch (type) {
    case FieldType::kUInt8: return 1;
    case FieldType::kInt8: return 2;
    case FieldType::kUInt16: return 3;
    case FieldType::kInt16: return 4;
    case FieldType::kUInt32: return 5;
    case FieldType::kInt32: return 6;
    case FieldType::kFloat32: return 9;
    case FieldType::kFloat64: return 10;
  }
  return 10;
}

}  // namespace

bool IsExtraBytesRecord(const char* record_header) {
  return FixedString(record_header + 2, 16) == "LASF_Spec" && Get<uint16_t>(record_header + 18) == 4;
}

std::vector<ExtraField> ParseExtraBytes(const std::string& path, const char* data, size_t size,
                                        int standard_length, int record_length) {
  if (size % kDescriptorSize != 0) {
    BadHeader(path, "Extra Bytes VLR of " + std::to_string(size) +
                        " bytes is not a whole number of 192-byte descriptors");
  }
  std::vector<ExtraField> fields;
  int offset = standard_length;
  for (size_t d = 0; d < size / kDescriptorSize; ++d) {
    const char* desc = data + d * kDescriptorSize;
    const int type = uint8_t(desc[2]);
    const int options = uint8_t(desc[3]);
    std::string name = FixedString(desc + 4, 32);
    if (name.empty()) name = "extra_" + std::to_string(d);
    if (type == 0) {  // undocumented bytes: their count is in `options`, skipped
      offset += options;
      continue;
    }
    if (type > 30) BadHeader(path, "Extra Bytes field '" + name + "' has unknown data type " + std::to_string(type));
    // Types 11–30 are the deprecated 2- and 3-element arrays of types 1–10.
    const int base = (type - 1) % 10 + 1;
    const int count = (type - 1) / 10 + 1;
    for (int k = 0; k < count; ++k) {
      ExtraField f;
      f.name = count > 1 ? name + "[" + std::to_string(k) + "]" : name;
      f.record_offset = offset;
      f.las_type = base;
      const bool scaled = (options & 0x08) != 0, shifted = (options & 0x10) != 0;
      if (scaled) f.scale = Get<double>(desc + 112 + 8 * k);
      if (shifted) f.add = Get<double>(desc + 136 + 8 * k);
      f.type = scaled || shifted ? FieldType::kFloat64 : FieldTypeOfLas(base);
      fields.push_back(f);
      offset += kLasTypeSize[base];
    }
  }
  if (offset > record_length) {
    BadHeader(path, "Extra Bytes VLR describes " + std::to_string(offset - standard_length) +
                        " bytes per point but records have " +
                        std::to_string(record_length - standard_length) + " after the standard fields");
  }
  return fields;
}

double DecodeExtra(const ExtraField& f, const char* record) {
  const char* p = record + f.record_offset;
  double raw;
  if (f.las_type == 7) {
    raw = double(Get<uint64_t>(p));
  } else if (f.las_type == 8) {
    raw = double(Get<int64_t>(p));
  } else {
    raw = LoadValue(FieldTypeOfLas(f.las_type), p);
  }
  return raw * f.scale + f.add;
}

void WriteExtraBytesVlr(const std::vector<const PointField*>& fields, char* vlr) {
  std::memcpy(vlr + 2, "LASF_Spec", 9);
  Put<uint16_t>(vlr + 18, 4);
  Put<uint16_t>(vlr + 20, uint16_t(kDescriptorSize * fields.size()));
  std::memcpy(vlr + 22, "Extra Bytes", 11);
  for (size_t e = 0; e < fields.size(); ++e) {
    char* d = vlr + kVlrHeaderSize + e * kDescriptorSize;
    d[2] = char(LasTypeOf(fields[e]->type));
    std::memcpy(d + 4, fields[e]->name.data(), fields[e]->name.size());
  }
}

}  // namespace forestinv::io::las
