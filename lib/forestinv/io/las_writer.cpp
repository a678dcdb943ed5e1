// WriteLas: LAS 1.4 point format 6 or 7, with an Extra Bytes VLR for every
// field that is not a standard attribute (see las.hpp).
#include <algorithm>
#include <cmath>
#include <cstring>
#include <fstream>
#include <limits>

#include "forestinv/core/error.hpp"
#include "forestinv/io/cloud_file.hpp"
#include "forestinv/io/las.hpp"
#include "forestinv/io/las_extra_bytes.hpp"
#include "forestinv/io/las_format.hpp"

namespace forestinv::io {
namespace {

using las::kDescriptorSize;
using las::kHeaderSize14;
using las::kVlrHeaderSize;
using las::Put;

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

void WriteLas(const std::string& path, const PointCloud& cloud, const std::string& crs_wkt) {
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
  const las::RecordLayout layout = las::LayoutOf(format);

  std::vector<const PointField*> extras;
  int record_length = las::kStandardLength[format];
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
  const size_t extras_bytes = extras.empty() ? 0 : kVlrHeaderSize + kDescriptorSize * extras.size();
  // The OGC WKT VLR: the text with its terminating NUL.
  if (crs_wkt.size() + 1 > 65535) throw Error(path + ": coordinate system WKT over 65534 characters");
  const size_t wkt_bytes = crs_wkt.empty() ? 0 : kVlrHeaderSize + crs_wkt.size() + 1;
  const size_t vlr_bytes = extras_bytes + wkt_bytes;
  Put<uint32_t>(h + 96, uint32_t(kHeaderSize14 + vlr_bytes));
  Put<uint32_t>(h + 100, (extras.empty() ? 0 : 1) + (crs_wkt.empty() ? 0 : 1));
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

  head.resize(kHeaderSize14 + vlr_bytes, '\0');
  if (!extras.empty()) las::WriteExtraBytesVlr(extras, head.data() + kHeaderSize14);
  if (!crs_wkt.empty()) {
    char* v = head.data() + kHeaderSize14 + extras_bytes;
    std::memcpy(v + 2, "LASF_Projection", 15);
    Put<uint16_t>(v + 18, 2112);
    Put<uint16_t>(v + 20, uint16_t(crs_wkt.size() + 1));
    std::memcpy(v + 22, "OGC WKT", 7);
    std::memcpy(v + kVlrHeaderSize, crs_wkt.data(), crs_wkt.size());
  }

  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  if (!out) throw Error(path + ": cannot open for writing");
  out.write(head.data(), std::streamsize(head.size()));
  const size_t rl = size_t(record_length);
  const size_t block_points = std::max<size_t>(1, las::kBlockBytes / rl);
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
      char* extra = r + las::kStandardLength[format];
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
