#include "forestinv/io/las_header.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>

#include "forestinv/core/error.hpp"
#include "forestinv/io/crs.hpp"

namespace forestinv::io {
namespace las {
namespace {

// Smallest header of LAS 1.0–1.4: 1.3 added the waveform offset, 1.4 the EVLRs and 64-bit counts.
constexpr int kMinHeaderSize[5] = {227, 227, 227, 235, 375};

void ReadAt(std::ifstream& in, uint64_t offset, char* dst, size_t n, const std::string& path) {
  in.seekg(std::streamoff(offset));
  in.read(dst, std::streamsize(n));
  if (!in) throw Error(path + ": read error at byte " + std::to_string(offset));
}

constexpr uint16_t kWktRecord = 2112, kGeoKeysRecord = 34735;

bool IsCrsRecord(const char* record_header) {
  const uint16_t id = Get<uint16_t>(record_header + 18);
  return FixedString(record_header + 2, 16) == "LASF_Projection" && (id == kWktRecord || id == kGeoKeysRecord);
}

// Keeps the payload of a CRS record: WKT text (up to its NUL) or the GeoKey bytes.
void TakeCrs(const char* record_header, const char* payload, size_t size, std::string* wkt,
             std::vector<char>* geokeys) {
  if (!IsCrsRecord(record_header)) return;
  if (Get<uint16_t>(record_header + 18) == kWktRecord) {
    *wkt = FixedString(payload, size);
  } else {
    geokeys->assign(payload, payload + size);
  }
}

}  // namespace

std::string CrsFromGeoKeys(const char* data, size_t size) {
  constexpr uint16_t kProjected = 3072, kGeographic = 2048;
  if (size < 8) return "";
  const size_t keys = Get<uint16_t>(data + 6);
  int projected = 0, geographic = 0;
  for (size_t k = 0; k < keys && 8 + 8 * (k + 1) <= size; ++k) {
    const char* e = data + 8 + 8 * k;
    // Key id, tag location (0: the value is in the entry), count, value.
    if (Get<uint16_t>(e + 2) != 0) continue;
    const uint16_t id = Get<uint16_t>(e), value = Get<uint16_t>(e + 6);
    if (id == kProjected) projected = value;
    if (id == kGeographic) geographic = value;
  }
  // 32767 is "user-defined": no code to look up.
  const int code = projected > 0 && projected != 32767 ? projected : geographic != 32767 ? geographic : 0;
  return code > 0 ? CrsWktOfEpsg(code) : "";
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
  std::string wkt;
  std::vector<char> geokeys;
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
    if (IsExtraBytesRecord(v)) {
      p.extras = ParseExtraBytes(path, v + kVlrHeaderSize, length, standard_length, hdr.record_length);
    }
    TakeCrs(v, v + kVlrHeaderSize, length, &wkt, &geokeys);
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
      if (IsExtraBytesRecord(e) || IsCrsRecord(e)) {
        std::vector<char> payload(length);
        ReadAt(in, evlr_pos + kEvlrHeaderSize, payload.data(), payload.size(), path);
        if (IsExtraBytesRecord(e)) {
          p.extras = ParseExtraBytes(path, payload.data(), payload.size(), standard_length, hdr.record_length);
        }
        TakeCrs(e, payload.data(), payload.size(), &wkt, &geokeys);
      }
      evlr_pos += kEvlrHeaderSize + length;
    }
  }
  for (const ExtraField& f : p.extras) hdr.extra_fields.push_back(f.name);
  hdr.crs_wkt = !wkt.empty() ? wkt : CrsFromGeoKeys(geokeys.data(), geokeys.size());
  return p;
}

std::ifstream OpenForReading(const std::string& path) {
  if (!std::filesystem::exists(path)) throw Error(path + ": no such file");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(path + ": cannot open for reading");
  return in;
}

}  // namespace las

LasHeader ReadLasHeader(const std::string& path) {
  std::ifstream in = las::OpenForReading(path);
  return las::ParseHeader(path, in).header;
}

}  // namespace forestinv::io
