#include "forestinv/io/las.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>

#include "forestinv/core/error.hpp"
#include "forestinv/io/cloud_file.hpp"

namespace forestinv::io {
namespace {

// LAS is little-endian; on a little-endian host a memcpy is the whole decode.
static_assert(__BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__, "the LAS codec assumes a little-endian host");

template <class T>
T Get(const char* p) {
  T v;
  std::memcpy(&v, p, sizeof(T));
  return v;
}
template <class T>
void Put(char* p, T v) {
  std::memcpy(p, &v, sizeof(T));
}

constexpr int kHeaderSize14 = 375;
constexpr int kVlrHeaderSize = 54;
constexpr int kEvlrHeaderSize = 60;
constexpr int kDescriptorSize = 192;  // one Extra Bytes descriptor (LAS 1.4 R15 table 24)
// Bytes of the standard record of point formats 0–10.
constexpr int kStandardLength[11] = {20, 28, 26, 34, 57, 63, 30, 36, 38, 59, 67};
// Smallest header of LAS 1.0–1.4: 1.3 added the waveform offset, 1.4 the EVLRs and 64-bit counts.
constexpr int kMinHeaderSize[5] = {227, 227, 227, 235, 375};
// Reading in blocks of this size keeps memory flat and the syscalls few.
constexpr size_t kBlockBytes = size_t{4} << 20;

// Where the optional attributes sit in a record (-1: absent).
struct RecordLayout {
  bool extended = false;  // formats 6–10: 4-bit return numbers, classification in its own byte
  int gps_time = -1, rgb = -1, nir = -1;
};

RecordLayout LayoutOf(int format) {
  RecordLayout l;
  l.extended = format >= 6;
  if (format == 1 || format == 3 || format == 4 || format == 5) l.gps_time = 20;
  if (format >= 6) l.gps_time = 22;
  if (format == 2) l.rgb = 20;
  if (format == 3 || format == 5) l.rgb = 28;
  if (format == 7 || format == 8 || format == 10) l.rgb = 30;
  if (format == 8 || format == 10) l.nir = 36;
  return l;
}

// An Extra Bytes field as the VLR describes it. LAS data types 1–10 are
// uchar, char, ushort, short, ulong, long, ulonglong, longlong, float, double.
struct ExtraField {
  std::string name;
  int record_offset = 0;
  int las_type = 1;
  FieldType type = FieldType::kUInt8;  // as it lands in the PointCloud
  double scale = 1.0, add = 0.0;
};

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

[[noreturn]] void BadHeader(const std::string& path, const std::string& why) {
  throw Error(path + ": bad LAS header: " + why);
}

std::string FixedString(const char* p, size_t n) { return std::string(p, strnlen(p, n)); }

// Parses Extra Bytes descriptors; the fields start right after the standard record.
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

struct ParsedHeader {
  LasHeader header;
  uint64_t point_offset = 0;
  RecordLayout layout;
  std::vector<ExtraField> extras;
};

void ReadAt(std::ifstream& in, uint64_t offset, char* dst, size_t n, const std::string& path) {
  in.seekg(std::streamoff(offset));
  in.read(dst, std::streamsize(n));
  if (!in) throw Error(path + ": read error at byte " + std::to_string(offset));
}

ParsedHeader ParseHeader(const std::string& path, std::ifstream& in) {
  std::error_code ec;
  const uint64_t file_size = std::filesystem::file_size(path, ec);
  if (ec) throw Error(path + ": no such file");
  if (file_size < 227) throw Error(path + ": not a LAS file (only " + std::to_string(file_size) + " bytes)");
  char h[kHeaderSize14] = {};
  ReadAt(in, 0, h, std::min<uint64_t>(file_size, kHeaderSize14), path);
  if (std::memcmp(h, "LASF", 4) != 0) {
    throw Error(path + ": not a LAS file (signature \"" + FixedString(h, 4) + "\", expected \"LASF\")");
  }
  ParsedHeader p;
  LasHeader& hdr = p.header;
  hdr.version_major = uint8_t(h[24]);
  hdr.version_minor = uint8_t(h[25]);
  const std::string version = std::to_string(hdr.version_major) + "." + std::to_string(hdr.version_minor);
  if (hdr.version_major != 1 || hdr.version_minor > 4) BadHeader(path, "unsupported version " + version);
  const uint16_t header_size = Get<uint16_t>(h + 94);
  if (header_size < kMinHeaderSize[hdr.version_minor] || header_size > file_size) {
    BadHeader(path, "header size " + std::to_string(header_size) + " is impossible for LAS " + version +
                        " (at least " + std::to_string(kMinHeaderSize[hdr.version_minor]) + ", file " +
                        std::to_string(file_size) + " bytes)");
  }
  p.point_offset = Get<uint32_t>(h + 96);
  if (p.point_offset < header_size || p.point_offset > file_size) {
    BadHeader(path, "point data offset " + std::to_string(p.point_offset) + " lies outside [" +
                        std::to_string(header_size) + ", " + std::to_string(file_size) + "]");
  }
  const uint32_t vlr_count = Get<uint32_t>(h + 100);
  const int format_byte = uint8_t(h[104]);
  if ((format_byte & 0xC0) != 0) {
    throw Error(path + ": LAZ-compressed points (format byte " + std::to_string(format_byte) +
                "); decompress the file first, e.g. laszip -i in.laz -o out.las");
  }
  if (format_byte > 10) BadHeader(path, "unknown point data format " + std::to_string(format_byte));
  hdr.point_format = format_byte;
  hdr.record_length = Get<uint16_t>(h + 105);
  const int standard_length = kStandardLength[hdr.point_format];
  if (hdr.record_length < standard_length) {
    BadHeader(path, "point record length " + std::to_string(hdr.record_length) + " is shorter than the " +
                        std::to_string(standard_length) + " bytes of point format " +
                        std::to_string(hdr.point_format));
  }
  hdr.point_count = Get<uint32_t>(h + 107);
  // LAS 1.4 moved the count to 64 bits; the legacy field may be 0 (and must be for formats 6–10).
  if (hdr.version_minor >= 4 && Get<uint64_t>(h + 247) != 0) hdr.point_count = Get<uint64_t>(h + 247);
  for (int a = 0; a < 3; ++a) {
    hdr.scale[a] = Get<double>(h + 131 + 8 * a);
    hdr.offset[a] = Get<double>(h + 155 + 8 * a);
    hdr.max_xyz[a] = Get<double>(h + 179 + 16 * a);
    hdr.min_xyz[a] = Get<double>(h + 187 + 16 * a);
    if (!(hdr.scale[a] > 0) || !std::isfinite(hdr.scale[a]) || !std::isfinite(hdr.offset[a])) {
      BadHeader(path, "scale " + std::to_string(hdr.scale[a]) + " / offset " + std::to_string(hdr.offset[a]) +
                          " of axis " + "xyz"[a] + " is not a positive finite number");
    }
  }
  const uint64_t room = file_size - p.point_offset;
  if (hdr.point_count > room / hdr.record_length) {
    BadHeader(path, std::to_string(hdr.point_count) + " points of " + std::to_string(hdr.record_length) +
                        " bytes from offset " + std::to_string(p.point_offset) + " do not fit in the file's " +
                        std::to_string(file_size) + " bytes (truncated?)");
  }
  p.layout = LayoutOf(hdr.point_format);

  // VLRs sit between the header and the point data.
  std::vector<char> vlrs(p.point_offset - header_size);
  if (!vlrs.empty()) ReadAt(in, header_size, vlrs.data(), vlrs.size(), path);
  size_t pos = 0;
  for (uint32_t i = 0; i < vlr_count; ++i) {
    if (pos + kVlrHeaderSize > vlrs.size()) {
      BadHeader(path, "VLR " + std::to_string(i) + " of " + std::to_string(vlr_count) +
                          " runs past the point data offset");
    }
    const char* v = vlrs.data() + pos;
    const uint16_t length = Get<uint16_t>(v + 20);
    if (pos + kVlrHeaderSize + length > vlrs.size()) {
      BadHeader(path, "VLR " + std::to_string(i) + " (" + std::to_string(length) +
                          " bytes) runs past the point data offset");
    }
    if (FixedString(v + 2, 16) == "LASF_Spec" && Get<uint16_t>(v + 18) == 4) {
      p.extras = ParseExtraBytes(path, v + kVlrHeaderSize, length, standard_length, hdr.record_length);
    }
    pos += kVlrHeaderSize + length;
  }
  // LAS 1.4 may keep the Extra Bytes descriptors in an extended VLR after the points.
  if (hdr.version_minor >= 4) {
    uint64_t evlr_pos = Get<uint64_t>(h + 235);
    const uint32_t evlr_count = Get<uint32_t>(h + 243);
    for (uint32_t i = 0; i < evlr_count; ++i) {
      char e[kEvlrHeaderSize];
      if (evlr_pos + kEvlrHeaderSize > file_size) BadHeader(path, "EVLR " + std::to_string(i) + " lies past the end");
      ReadAt(in, evlr_pos, e, kEvlrHeaderSize, path);
      const uint64_t length = Get<uint64_t>(e + 20);
      if (length > file_size - evlr_pos - kEvlrHeaderSize) {
        BadHeader(path, "EVLR " + std::to_string(i) + " (" + std::to_string(length) + " bytes) runs past the end");
      }
      if (FixedString(e + 2, 16) == "LASF_Spec" && Get<uint16_t>(e + 18) == 4) {
        std::vector<char> payload(length);
        ReadAt(in, evlr_pos + kEvlrHeaderSize, payload.data(), payload.size(), path);
        p.extras = ParseExtraBytes(path, payload.data(), payload.size(), standard_length, hdr.record_length);
      }
      evlr_pos += kEvlrHeaderSize + length;
    }
  }
  for (const ExtraField& f : p.extras) hdr.extra_fields.push_back(f.name);
  return p;
}

std::ifstream OpenForReading(const std::string& path) {
  if (!std::filesystem::exists(path)) throw Error(path + ": no such file");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(path + ": cannot open for reading");
  return in;
}

}  // namespace

LasHeader ReadLasHeader(const std::string& path) {
  std::ifstream in = OpenForReading(path);
  return ParseHeader(path, in).header;
}

PointCloud ReadLas(const std::string& path, LasHeader* header) {
  std::ifstream in = OpenForReading(path);
  ParsedHeader p = ParseHeader(path, in);
  const LasHeader& hdr = p.header;
  const RecordLayout& layout = p.layout;
  const size_t n = hdr.point_count;

  PointCloud cloud;
  cloud.xyz.resize(n);
  // All fields first: AddField may reallocate, so pointers are taken afterwards.
  cloud.AddField("intensity", FieldType::kUInt16);
  cloud.AddField("return_number", FieldType::kUInt8);
  cloud.AddField("number_of_returns", FieldType::kUInt8);
  cloud.AddField("classification", FieldType::kUInt8);
  if (layout.gps_time >= 0) cloud.AddField("gps_time", FieldType::kFloat64);
  if (layout.rgb >= 0) {
    for (const char* c : {"red", "green", "blue"}) cloud.AddField(c, FieldType::kUInt16);
  }
  if (layout.nir >= 0) cloud.AddField("nir", FieldType::kUInt16);
  for (ExtraField& f : p.extras) {
    if (cloud.HasField(f.name)) f.name += "_extra";  // never silently merge with a standard attribute
    cloud.AddField(f.name, f.type);
  }
  double* intensity = cloud.FindField("intensity")->values.data();
  double* return_number = cloud.FindField("return_number")->values.data();
  double* number_of_returns = cloud.FindField("number_of_returns")->values.data();
  double* classification = cloud.FindField("classification")->values.data();
  double* gps_time = layout.gps_time >= 0 ? cloud.FindField("gps_time")->values.data() : nullptr;
  double* rgb[3] = {nullptr, nullptr, nullptr};
  if (layout.rgb >= 0) {
    rgb[0] = cloud.FindField("red")->values.data();
    rgb[1] = cloud.FindField("green")->values.data();
    rgb[2] = cloud.FindField("blue")->values.data();
  }
  double* nir = layout.nir >= 0 ? cloud.FindField("nir")->values.data() : nullptr;
  std::vector<double*> extra_values;
  for (const ExtraField& f : p.extras) extra_values.push_back(cloud.FindField(f.name)->values.data());

  const size_t rl = size_t(hdr.record_length);
  const size_t block_points = std::max<size_t>(1, kBlockBytes / rl);
  std::vector<char> block(std::min(n, block_points) * rl);
  in.seekg(std::streamoff(p.point_offset));
  for (size_t first = 0; first < n; first += block_points) {
    const size_t count = std::min(block_points, n - first);
    in.read(block.data(), std::streamsize(count * rl));
    if (!in) throw Error(path + ": read error in the point data near point " + std::to_string(first));
    for (size_t k = 0; k < count; ++k) {
      const char* r = block.data() + k * rl;
      const size_t i = first + k;
      for (int a = 0; a < 3; ++a) cloud.xyz[i][a] = Get<int32_t>(r + 4 * a) * hdr.scale[a] + hdr.offset[a];
      intensity[i] = Get<uint16_t>(r + 12);
      const uint8_t returns = uint8_t(r[14]);
      if (layout.extended) {
        return_number[i] = returns & 0x0F;
        number_of_returns[i] = returns >> 4;
        classification[i] = uint8_t(r[16]);
      } else {
        return_number[i] = returns & 0x07;
        number_of_returns[i] = (returns >> 3) & 0x07;
        classification[i] = uint8_t(r[15]) & 0x1F;  // the top 3 bits are synthetic/key-point/withheld flags
      }
      if (gps_time != nullptr) gps_time[i] = Get<double>(r + layout.gps_time);
      if (rgb[0] != nullptr) {
        for (int c = 0; c < 3; ++c) rgb[c][i] = Get<uint16_t>(r + layout.rgb + 2 * c);
      }
      if (nir != nullptr) nir[i] = Get<uint16_t>(r + layout.nir);
      for (size_t e = 0; e < p.extras.size(); ++e) extra_values[e][i] = DecodeExtra(p.extras[e], r);
    }
  }
  if (header != nullptr) *header = hdr;
  return cloud;
}

namespace {

// Attributes the writer maps onto the standard record; every other field becomes an Extra Bytes field.
bool IsStandardAttribute(const std::string& name) {
  static const char* kNames[] = {"intensity", "classification", "gps_time", "return_number",
                                 "number_of_returns", "red", "green", "blue"};
  return std::any_of(std::begin(kNames), std::end(kNames), [&](const char* s) { return name == s; });
}

// Value of an optional field, or `fallback` when the cloud lacks it.
double ValueOr(const PointField* f, size_t i, double fallback) { return f != nullptr ? f->values[i] : fallback; }

int ClampedInt(double v, int lo, int hi) {
  if (!std::isfinite(v)) return lo;
  return int(std::clamp(std::lround(v), long(lo), long(hi)));
}

}  // namespace

void WriteLas(const std::string& path, const PointCloud& cloud) {
  cloud.CheckConsistent();
  const size_t n = cloud.size();
  const PointField* intensity = cloud.FindField("intensity");
  const PointField* classification = cloud.FindField("classification");
  const PointField* gps_time = cloud.FindField("gps_time");
  const PointField* return_number = cloud.FindField("return_number");
  const PointField* number_of_returns = cloud.FindField("number_of_returns");
  const PointField* rgb[3] = {cloud.FindField("red"), cloud.FindField("green"), cloud.FindField("blue")};
  const bool has_rgb = rgb[0] != nullptr || rgb[1] != nullptr || rgb[2] != nullptr;
  const int format = has_rgb ? 7 : 6;
  const RecordLayout layout = LayoutOf(format);

  std::vector<const PointField*> extras;
  int record_length = kStandardLength[format];
  for (const PointField& f : cloud.fields()) {
    if (IsStandardAttribute(f.name)) continue;
    if (f.name.size() > 32) {
      throw Error(path + ": field name '" + f.name + "' is longer than the 32 characters of a LAS Extra Bytes name");
    }
    extras.push_back(&f);
    record_length += FieldTypeSize(f.type);
  }
  if (record_length > 65535) throw Error(path + ": " + std::to_string(extras.size()) + " fields exceed the LAS record size");

  Eigen::Vector3d lo = n > 0 ? cloud.xyz[0] : Eigen::Vector3d::Zero();
  Eigen::Vector3d hi = lo;
  for (size_t i = 0; i < n; ++i) {
    if (!cloud.xyz[i].allFinite()) {
      throw Error(path + ": point " + std::to_string(i) + " has a non-finite coordinate, which LAS cannot store");
    }
    lo = lo.cwiseMin(cloud.xyz[i]);
    hi = hi.cwiseMax(cloud.xyz[i]);
  }
  const double scale = 0.001;
  // Offsetting at the floor of the minimum keeps every integer non-negative and
  // the extent, not the georeferenced magnitude, bounded by int32.
  const Eigen::Vector3d offset = lo.array().floor();
  const double max_span = (hi - offset).maxCoeff() / scale;
  if (max_span > double(std::numeric_limits<int32_t>::max())) {
    throw Error(path + ": cloud extent of " + std::to_string((hi - lo).maxCoeff()) +
                " m exceeds what LAS int32 coordinates hold at a 0.001 m scale");
  }
  auto quantize = [&](double v, int a) { return int32_t(std::llround((v - offset[a]) / scale)); };

  uint64_t by_return[15] = {};
  for (size_t i = 0; i < n; ++i) {
    const int r = ClampedInt(ValueOr(return_number, i, 1), 0, 15);
    if (r >= 1) ++by_return[r - 1];
  }

  std::vector<char> head(kHeaderSize14, '\0');
  char* h = head.data();
  std::memcpy(h, "LASF", 4);
  // Bit 4 (WKT) is required for point formats 6–10; creation date left 0 so
  // the same cloud always gives the same bytes.
  Put<uint16_t>(h + 6, 0x10);
  h[24] = 1;
  h[25] = 4;
  std::memcpy(h + 26, "forestinv", 9);
  std::memcpy(h + 58, "forestinv", 9);
  Put<uint16_t>(h + 94, kHeaderSize14);
  const size_t vlr_bytes = extras.empty() ? 0 : kVlrHeaderSize + kDescriptorSize * extras.size();
  Put<uint32_t>(h + 96, uint32_t(kHeaderSize14 + vlr_bytes));
  Put<uint32_t>(h + 100, extras.empty() ? 0 : 1);
  h[104] = char(format);
  Put<uint16_t>(h + 105, uint16_t(record_length));
  // Legacy 32-bit counts stay 0, as LAS 1.4 requires for formats 6–10.
  for (int a = 0; a < 3; ++a) {
    Put<double>(h + 131 + 8 * a, scale);
    Put<double>(h + 155 + 8 * a, offset[a]);
    Put<double>(h + 179 + 16 * a, n == 0 ? 0.0 : quantize(hi[a], a) * scale + offset[a]);
    Put<double>(h + 187 + 16 * a, n == 0 ? 0.0 : quantize(lo[a], a) * scale + offset[a]);
  }
  Put<uint64_t>(h + 247, n);
  for (int r = 0; r < 15; ++r) Put<uint64_t>(h + 255 + 8 * r, by_return[r]);

  if (!extras.empty()) {
    head.resize(kHeaderSize14 + vlr_bytes, '\0');
    char* v = head.data() + kHeaderSize14;
    std::memcpy(v + 2, "LASF_Spec", 9);
    Put<uint16_t>(v + 18, 4);
    Put<uint16_t>(v + 20, uint16_t(kDescriptorSize * extras.size()));
    std::memcpy(v + 22, "Extra Bytes", 11);
    for (size_t e = 0; e < extras.size(); ++e) {
      char* d = v + kVlrHeaderSize + e * kDescriptorSize;
      d[2] = char(LasTypeOf(extras[e]->type));
      std::memcpy(d + 4, extras[e]->name.data(), extras[e]->name.size());
    }
  }

  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  if (!out) throw Error(path + ": cannot open for writing");
  out.write(head.data(), std::streamsize(head.size()));
  const size_t rl = size_t(record_length);
  const size_t block_points = std::max<size_t>(1, kBlockBytes / rl);
  std::vector<char> block(std::min(n, block_points) * rl);
  for (size_t first = 0; first < n; first += block_points) {
    const size_t count = std::min(block_points, n - first);
    std::fill(block.begin(), block.end(), '\0');
    for (size_t k = 0; k < count; ++k) {
      char* r = block.data() + k * rl;
      const size_t i = first + k;
      for (int a = 0; a < 3; ++a) Put<int32_t>(r + 4 * a, quantize(cloud.xyz[i][a], a));
      Put<uint16_t>(r + 12, uint16_t(ClampedInt(ValueOr(intensity, i, 0), 0, 65535)));
      const int rn = ClampedInt(ValueOr(return_number, i, 1), 0, 15);
      const int nr = ClampedInt(ValueOr(number_of_returns, i, 1), 0, 15);
      r[14] = char(rn | (nr << 4));
      r[16] = char(ClampedInt(ValueOr(classification, i, 0), 0, 255));
      Put<double>(r + layout.gps_time, ValueOr(gps_time, i, 0.0));
      if (has_rgb) {
        for (int c = 0; c < 3; ++c) {
          Put<uint16_t>(r + layout.rgb + 2 * c, uint16_t(ClampedInt(ValueOr(rgb[c], i, 0), 0, 65535)));
        }
      }
      char* extra = r + kStandardLength[format];
      for (const PointField* f : extras) {
        StoreValue(f->type, f->values[i], extra);
        extra += FieldTypeSize(f->type);
      }
    }
    out.write(block.data(), std::streamsize(count * rl));
  }
  out.close();
  if (!out) throw Error(path + ": write failed (disk full or removed?)");
}

}  // namespace forestinv::io
