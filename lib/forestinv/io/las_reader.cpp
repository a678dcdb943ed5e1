// ReadLas: the point records of LAS 1.2–1.4, formats 0–10, read in blocks
// and decoded into named PointCloud fields (see las.hpp).
#include <algorithm>
#include <fstream>

#include "forestinv/core/error.hpp"
#include "forestinv/io/las.hpp"
#include "forestinv/io/las_extra_bytes.hpp"
#include "forestinv/io/las_format.hpp"
#include "forestinv/io/las_header.hpp"

namespace forestinv::io {
namespace {

using las::ExtraField;
using las::Get;

}  // namespace

PointCloud ReadLas(const std::string& path, LasHeader* header) {
  std::ifstream in = las::OpenForReading(path);
  las::ParsedHeader p = las::ParseHeader(path, in);
  const LasHeader& hdr = p.header;
  const las::RecordLayout& layout = p.layout;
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
  const size_t block_points = std::max<size_t>(1, las::kBlockBytes / rl);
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
      for (size_t e = 0; e < p.extras.size(); ++e) extra_values[e][i] = las::DecodeExtra(p.extras[e], r);
    }
  }
  if (header != nullptr) *header = hdr;
  return cloud;
}

}  // namespace forestinv::io
