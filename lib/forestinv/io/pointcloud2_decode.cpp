#include "forestinv/io/pointcloud2_decode.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>

#include "forestinv/core/error.hpp"
#include "forestinv/io/point_time_detect.hpp"
#include "forestinv/io/pointcloud2_fields.hpp"

namespace forestinv::io {
namespace {

constexpr bool kHostBigEndian = __BYTE_ORDER__ == __ORDER_BIG_ENDIAN__;

using Loader = double (*)(const uint8_t*);

template <typename T, bool kSwap>
double Load(const uint8_t* p) {
  T v;
  if constexpr (kSwap) {
    uint8_t b[sizeof(T)];
    for (size_t i = 0; i < sizeof(T); ++i) b[i] = p[sizeof(T) - 1 - i];
    std::memcpy(&v, b, sizeof(T));
  } else {
    std::memcpy(&v, p, sizeof(T));
  }
  return static_cast<double>(v);
}

template <bool kSwap>
Loader LoaderFor(uint8_t datatype) {
  switch (datatype) {
    case kPfInt8:
      return &Load<int8_t, kSwap>;
    case kPfUInt8:
      return &Load<uint8_t, kSwap>;
    case kPfInt16:
      return &Load<int16_t, kSwap>;
    case kPfUInt16:
      return &Load<uint16_t, kSwap>;
    case kPfInt32:
      return &Load<int32_t, kSwap>;
    case kPfUInt32:
      return &Load<uint32_t, kSwap>;
    case kPfFloat32:
      return &Load<float, kSwap>;
    case kPfFloat64:
      return &Load<double, kSwap>;
    default:
      return nullptr;
  }
}

uint32_t CodeSize(uint8_t datatype) {
  static const uint32_t kSizes[] = {0, 1, 1, 2, 2, 4, 4, 4, 8};
  return datatype >= 1 && datatype <= 8 ? kSizes[datatype] : 0;
}

FieldType CodeToFieldType(uint8_t datatype) {
  switch (datatype) {
    case kPfInt8:
      return FieldType::kInt8;
    case kPfUInt8:
      return FieldType::kUInt8;
    case kPfInt16:
      return FieldType::kInt16;
    case kPfUInt16:
      return FieldType::kUInt16;
    case kPfInt32:
      return FieldType::kInt32;
    case kPfUInt32:
      return FieldType::kUInt32;
    case kPfFloat64:
      return FieldType::kFloat64;
    default:
      return FieldType::kFloat32;
  }
}

// Validates the layout against the data so the decoding loop needs no checks.
void CheckLayout(const RawPointCloud2& cloud, const std::string& where) {
  const uint64_t n = uint64_t(cloud.width) * cloud.height;
  if (n == 0) return;
  if (cloud.point_step == 0) throw Error(where + ": PointCloud2 has point_step 0");
  for (const auto& f : cloud.fields) {
    const uint32_t size = CodeSize(f.datatype);
    if (size == 0) {
      throw Error(where + ": PointCloud2 field '" + f.name + "' has unknown datatype " +
                  std::to_string(int(f.datatype)));
    }
    if (uint64_t(f.offset) + size > cloud.point_step) {
      throw Error(where + ": PointCloud2 field '" + f.name + "' (offset " + std::to_string(f.offset) +
                  ") lies outside point_step " + std::to_string(cloud.point_step));
    }
  }
  const uint64_t row_bytes = uint64_t(cloud.width) * cloud.point_step;
  // One row needs no row_step to be read, and some drivers leave it 0 then;
  // any other row_step shorter than its row contradicts the layout.
  if (cloud.row_step < row_bytes && !(cloud.height == 1 && cloud.row_step == 0)) {
    throw Error(where + ": PointCloud2 row_step " + std::to_string(cloud.row_step) +
                " is smaller than width * point_step = " + std::to_string(row_bytes));
  }
  const uint64_t needed = uint64_t(cloud.height - 1) * cloud.row_step + row_bytes;
  if (cloud.data_size < needed) {
    throw Error(where + ": PointCloud2 data has " + std::to_string(cloud.data_size) + " bytes but " +
                std::to_string(cloud.width) + " x " + std::to_string(cloud.height) + " points need " +
                std::to_string(needed));
  }
}

}  // namespace

const char* PointFieldCodeName(uint8_t datatype) {
  static const char* kNames[] = {"?",     "int8",   "uint8",   "int16",  "uint16",
                                 "int32", "uint32", "float32", "float64"};
  return datatype >= 1 && datatype <= 8 ? kNames[datatype] : "?";
}

PointCloud2DecodeResult DecodePointCloud2(const RawPointCloud2& cloud,
                                          const PointCloud2DecodeOptions& options, const std::string& where) {
  CheckLayout(cloud, where);
  const uint64_t num_points = uint64_t(cloud.width) * cloud.height;
  if (options.max_points > 0 && num_points > options.max_points) {
    throw Error(where + ": scan of " + std::to_string(num_points) + " points exceeds input.max_points_per_scan = " +
                std::to_string(options.max_points) + " (a whole map on the LiDAR topic?); raise it to read such scans");
  }
  const RawPointField* fx = FindRawField(cloud, "x");
  const RawPointField* fy = FindRawField(cloud, "y");
  const RawPointField* fz = FindRawField(cloud, "z");
  if (!fx || !fy || !fz) {
    throw Error(where + ": PointCloud2 has no x/y/z fields (fields: " + RawFieldNames(cloud) + ")");
  }
  const bool swap = cloud.is_bigendian != kHostBigEndian;
  auto loader = [swap](const RawPointField& f) {
    return swap ? LoaderFor<true>(f.datatype) : LoaderFor<false>(f.datatype);
  };
  struct Extra {
    const RawPointField* source;
    Loader load;
    std::vector<double>* out;
  };
  std::vector<Extra> extras;
  PointCloud2DecodeResult result;
  Scan& scan = result.scan;
  scan.stamp_ns = cloud.stamp_ns;
  scan.frame_id = cloud.frame_id;
  // Fields are created while the cloud is empty, so no values are allocated
  // twice; their addresses are taken once all exist.
  std::vector<std::pair<const RawPointField*, const char*>> wanted;
  for (const auto& [source, name] : {std::pair{"intensity", fields::kIntensity},
                                     {"reflectivity", "reflectivity"},
                                     {FindRawField(cloud, "ring") ? "ring" : "line", fields::kRing},
                                     {"tag", fields::kTag},
                                     {"label", fields::kLabel}}) {
    if (const RawPointField* f = FindRawField(cloud, source)) {
      scan.cloud.AddField(name, CodeToFieldType(f->datatype));
      wanted.emplace_back(f, name);
    }
  }
  // The candidate time field is read for every kept point, then interpreted.
  const RawPointField* time_field = FindPointTimeField(cloud, options);
  if (time_field) scan.cloud.AddField(fields::kTimeOffsetNs, FieldType::kFloat64);
  for (const auto& [f, name] : wanted) extras.push_back({f, loader(*f), &scan.cloud.FindField(name)->values});
  std::vector<double>* time_out = time_field ? &scan.cloud.FindField(fields::kTimeOffsetNs)->values : nullptr;
  const Loader lx = loader(*fx), ly = loader(*fy), lz = loader(*fz);
  const Loader lt = time_field ? loader(*time_field) : nullptr;
  // The usual layout (float32 x, y, z in host order) is read without indirection.
  const bool plain_xyz =
      !swap && fx->datatype == kPfFloat32 && fy->datatype == kPfFloat32 && fz->datatype == kPfFloat32;

  // Sized for every point, written by index, cut to the kept ones at the end.
  const size_t n = size_t(cloud.width) * cloud.height;
  std::vector<Eigen::Vector3d>& xyz_out = scan.cloud.xyz;
  xyz_out.resize(n);
  for (auto& e : extras) e.out->resize(n);
  if (time_out) time_out->resize(n);
  const double min_range2 = options.min_range_m * options.min_range_m;
  size_t kept = 0;
  // A cloud of width 0 has no points whatever its height (4 billion empty
  // rows took seconds; cdr_messages_fuzz timeout) and no row to point into.
  const uint32_t rows = n == 0 ? 0 : cloud.height;
  for (uint32_t r = 0; r < rows; ++r) {
    const uint8_t* row = cloud.data + size_t(r) * cloud.row_step;
    for (uint32_t c = 0; c < cloud.width; ++c) {
      const uint8_t* p = row + size_t(c) * cloud.point_step;
      Eigen::Vector3d xyz;
      if (plain_xyz) {
        float v[3];
        std::memcpy(&v[0], p + fx->offset, 4);
        std::memcpy(&v[1], p + fy->offset, 4);
        std::memcpy(&v[2], p + fz->offset, 4);
        xyz = Eigen::Vector3d(v[0], v[1], v[2]);
      } else {
        xyz = Eigen::Vector3d(lx(p + fx->offset), ly(p + fy->offset), lz(p + fz->offset));
      }
      const double time = lt ? lt(p + time_field->offset) : 0.0;
      if (!xyz.allFinite() || !std::isfinite(time)) {
        ++scan.dropped_invalid;
        continue;
      }
      if (xyz.squaredNorm() < min_range2) {
        ++result.dropped_near;
        continue;
      }
      xyz_out[kept] = xyz;
      for (auto& e : extras) (*e.out)[kept] = e.load(p + e.source->offset);
      if (time_out) (*time_out)[kept] = time;
      ++kept;
    }
  }
  xyz_out.resize(kept);
  for (auto& e : extras) e.out->resize(kept);
  if (time_out) time_out->resize(kept);

  static const std::vector<double> kNoTimes;
  result.time = ChooseTimeLayout(cloud, options, time_out ? *time_out : kNoTimes, where);
  const PointTimeLayout& t = result.time;
  scan.has_point_time = t.present && time_out && !time_out->empty();
  if (scan.has_point_time) {
    const double to_ns = t.seconds_per_unit * 1e9;
    // Subtract in the field's own unit first: absolute nanoseconds (~1.7e18)
    // keep their precision better than after scaling.
    double origin = 0.0;
    if (t.reference == PointTimeLayout::Reference::kAbsolute) {
      origin = double(cloud.stamp_ns) * (1e-9 / t.seconds_per_unit);
    } else if (t.reference == PointTimeLayout::Reference::kSensorClock) {
      origin = *std::min_element(time_out->begin(), time_out->end());
    }
    for (double& v : *time_out) v = (v - origin) * to_ns;
  } else if (time_out) {
    scan.cloud.RemoveField(fields::kTimeOffsetNs);
  }
  return result;
}

}  // namespace forestinv::io
