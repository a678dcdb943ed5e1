#include "forestinv/io/pointcloud2_encode.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <sstream>

#include "forestinv/core/error.hpp"

namespace forestinv::io {
namespace {

constexpr bool kHostBigEndian = __BYTE_ORDER__ == __ORDER_BIG_ENDIAN__;
constexpr int64_t kNsPerS = 1'000'000'000;
constexpr int64_t kMaxOffsetS = 10;

// What a field holds; the value is computed per point from ScanPoints or LabelPoints.
enum class Role {
  kX,
  kY,
  kZ,
  kIntensity,
  kReflectivity,
  kAmbient,
  kRangeMm,
  kRing,
  kTag,
  kTimeRelativeS,
  kTimeRelativeNs,
  kTimeAbsoluteNs,
  kTimeAbsoluteS,
  kLabel,
  kTreeId,
};

struct FieldSpec {
  const char* name;
  uint32_t offset;
  uint8_t datatype;
  Role role;
};

struct LayoutSpec {
  std::vector<FieldSpec> fields;
  uint32_t point_step;
};

// Offsets as the drivers produce them (see DriverLayout in the header). The
// PCL-based ones inherit PCL_ADD_POINT4D's 16-byte xyz block and
// EIGEN_ALIGN16's rounding of the struct size; the others are packed.
const LayoutSpec& SpecOf(DriverLayout layout) {
  static const LayoutSpec kLivox{{{"x", 0, kPfFloat32, Role::kX},
                                  {"y", 4, kPfFloat32, Role::kY},
                                  {"z", 8, kPfFloat32, Role::kZ},
                                  {"intensity", 12, kPfFloat32, Role::kIntensity},
                                  {"tag", 16, kPfUInt8, Role::kTag},
                                  {"line", 17, kPfUInt8, Role::kRing},
                                  {"timestamp", 18, kPfFloat64, Role::kTimeAbsoluteNs}},
                                 26};
  static const LayoutSpec kVelodyne{{{"x", 0, kPfFloat32, Role::kX},
                                     {"y", 4, kPfFloat32, Role::kY},
                                     {"z", 8, kPfFloat32, Role::kZ},
                                     {"intensity", 12, kPfFloat32, Role::kIntensity},
                                     {"ring", 16, kPfUInt16, Role::kRing},
                                     {"time", 18, kPfFloat32, Role::kTimeRelativeS}},
                                    22};
  static const LayoutSpec kOuster{{{"x", 0, kPfFloat32, Role::kX},
                                   {"y", 4, kPfFloat32, Role::kY},
                                   {"z", 8, kPfFloat32, Role::kZ},
                                   {"intensity", 16, kPfFloat32, Role::kIntensity},
                                   {"t", 20, kPfUInt32, Role::kTimeRelativeNs},
                                   {"reflectivity", 24, kPfUInt16, Role::kReflectivity},
                                   {"ring", 26, kPfUInt16, Role::kRing},
                                   {"ambient", 28, kPfUInt16, Role::kAmbient},
                                   {"range", 32, kPfUInt32, Role::kRangeMm}},
                                  48};
  static const LayoutSpec kHesai{{{"x", 0, kPfFloat32, Role::kX},
                                  {"y", 4, kPfFloat32, Role::kY},
                                  {"z", 8, kPfFloat32, Role::kZ},
                                  {"intensity", 16, kPfFloat32, Role::kIntensity},
                                  {"timestamp", 24, kPfFloat64, Role::kTimeAbsoluteS},
                                  {"ring", 32, kPfUInt16, Role::kRing}},
                                 48};
  switch (layout) {
    case DriverLayout::kLivoxRos2Driver:
      return kLivox;
    case DriverLayout::kVelodyne:
      return kVelodyne;
    case DriverLayout::kOuster:
      return kOuster;
    case DriverLayout::kHesai:
      return kHesai;
  }
  return kOuster;
}

const LayoutSpec& LabelSpec() {
  static const LayoutSpec kLabels{{{"x", 0, kPfFloat32, Role::kX},
                                   {"y", 4, kPfFloat32, Role::kY},
                                   {"z", 8, kPfFloat32, Role::kZ},
                                   {"label", 12, kPfUInt8, Role::kLabel},
                                   {"tree_id", 16, kPfInt32, Role::kTreeId}},
                                  20};
  return kLabels;
}

template <typename T>
void Put(T value, uint8_t* out) {
  std::memcpy(out, &value, sizeof(T));
}

// Every value arrives as a double that the field's type holds exactly (range
// checked by the caller), except float32 and float64 fields, which round once.
void Store(uint8_t datatype, double value, uint8_t* out) {
  switch (datatype) {
    case kPfInt8:
      return Put(static_cast<int8_t>(value), out);
    case kPfUInt8:
      return Put(static_cast<uint8_t>(value), out);
    case kPfInt16:
      return Put(static_cast<int16_t>(value), out);
    case kPfUInt16:
      return Put(static_cast<uint16_t>(value), out);
    case kPfInt32:
      return Put(static_cast<int32_t>(value), out);
    case kPfUInt32:
      return Put(static_cast<uint32_t>(value), out);
    case kPfFloat32:
      return Put(static_cast<float>(value), out);
    case kPfFloat64:
      return Put(value, out);
  }
}

// Absolute seconds from integer nanoseconds with a single rounding: whole
// seconds and the fraction are both exact in a double before they are added.
double AbsoluteSeconds(int64_t ns) {
  const int64_t whole = ns / kNsPerS;
  return double(whole) + double(ns - whole * kNsPerS) * 1e-9;
}

// Element i, or 0 for an absent or empty (optional) vector.
template <typename T>
T At(const std::vector<T>* v, size_t i) {
  return v == nullptr || v->empty() ? T(0) : (*v)[i];
}

// The per-point inputs of either encoder, borrowed from ScanPoints or
// LabelPoints; what a cloud lacks stays null.
struct Source {
  int64_t stamp_ns = 0;
  const std::vector<Eigen::Vector3f>* xyz_m = nullptr;
  const std::vector<float>* intensity = nullptr;
  const std::vector<int64_t>* time_offset_ns = nullptr;
  const std::vector<uint16_t>* ring = nullptr;
  const std::vector<uint8_t>* tag = nullptr;
  const std::vector<uint8_t>* label = nullptr;
  const std::vector<int32_t>* tree_id = nullptr;

  double Value(Role role, size_t i) const {
    const Eigen::Vector3f& p = (*xyz_m)[i];
    switch (role) {
      case Role::kX:
        return p.x();
      case Role::kY:
        return p.y();
      case Role::kZ:
        return p.z();
      case Role::kIntensity:
        return At(intensity, i);
      case Role::kReflectivity:
        // One return-strength value is all a scan carries; Ouster's
        // calibrated reflectivity gets it too, rounded into uint16.
        return std::round(std::clamp(double(At(intensity, i)), 0.0, 65535.0));
      case Role::kAmbient:
        return 0.0;  // no ambient light is modelled
      case Role::kRangeMm: {
        const double mm = std::round(double(p.norm()) * 1000.0);
        return std::isfinite(mm) ? std::min(mm, double(std::numeric_limits<uint32_t>::max())) : 0.0;
      }
      case Role::kRing:
        return At(ring, i);
      case Role::kTag:
        return At(tag, i);
      case Role::kTimeRelativeS:
        return double(At(time_offset_ns, i)) * 1e-9;
      case Role::kTimeRelativeNs:
        return double(At(time_offset_ns, i));
      case Role::kTimeAbsoluteNs:
        return double(stamp_ns + At(time_offset_ns, i));
      case Role::kTimeAbsoluteS:
        return AbsoluteSeconds(stamp_ns + At(time_offset_ns, i));
      case Role::kLabel:
        return At(label, i);
      case Role::kTreeId:
        return At(tree_id, i);
    }
    return 0.0;
  }
};

template <typename T>
void CheckLength(const std::vector<T>& v, bool optional, const char* name, size_t n,
                 const std::string& where) {
  if ((optional && v.empty()) || v.size() == n) return;
  throw Error(where + ": " + name + " has " + std::to_string(v.size()) + " values for " + std::to_string(n) +
              " points");
}

EncodedCloud Encode(const Source& source, const LayoutSpec& spec, int64_t stamp_ns,
                    const std::string& frame_id, const std::string& where) {
  const size_t n = source.xyz_m->size();
  // PointCloud2 serialises width, row_step and the data length as uint32.
  if (n > std::numeric_limits<uint32_t>::max() / spec.point_step) {
    throw Error(where + ": " + std::to_string(n) + " points do not fit one PointCloud2 message");
  }
  EncodedCloud out;
  RawPointCloud2& c = out.layout;
  c.stamp_ns = stamp_ns;
  c.frame_id = frame_id;
  c.height = 1;
  c.width = uint32_t(n);
  c.is_bigendian = kHostBigEndian;
  c.point_step = spec.point_step;
  c.row_step = c.width * c.point_step;
  for (const auto& f : spec.fields) c.fields.push_back({f.name, f.offset, f.datatype, 1});
  out.data.assign(size_t(c.row_step), 0);
  for (size_t i = 0; i < n; ++i) {
    uint8_t* point = out.data.data() + i * spec.point_step;
    for (const auto& f : spec.fields) Store(f.datatype, source.Value(f.role, i), point + f.offset);
    out.is_dense = out.is_dense && (*source.xyz_m)[i].allFinite();
  }
  return out;
}

std::string Where(const char* what, int64_t stamp_ns, const std::string& frame_id) {
  std::ostringstream s;
  s.precision(3);
  s << std::fixed << "encoding a " << what << " PointCloud2 (frame '" << frame_id << "', stamp "
    << stamp_ns * 1e-9 << " s)";
  return s.str();
}

}  // namespace

const char* DriverLayoutName(DriverLayout layout) {
  switch (layout) {
    case DriverLayout::kLivoxRos2Driver:
      return "livox";
    case DriverLayout::kVelodyne:
      return "velodyne";
    case DriverLayout::kOuster:
      return "ouster";
    case DriverLayout::kHesai:
      return "hesai";
  }
  return "?";
}

DriverLayout ParseDriverLayout(const std::string& name) {
  for (const DriverLayout l : {DriverLayout::kLivoxRos2Driver, DriverLayout::kVelodyne, DriverLayout::kOuster,
                               DriverLayout::kHesai}) {
    if (name == DriverLayoutName(l)) return l;
  }
  throw Error("unknown LiDAR driver layout \"" + name + "\" (expected livox, velodyne, ouster or hesai)");
}

RawPointCloud2 EncodedCloud::View() const {
  RawPointCloud2 view = layout;
  view.data = data.data();
  view.data_size = data.size();
  return view;
}

EncodedCloud EncodeScan(const ScanPoints& scan, DriverLayout layout) {
  const std::string where = Where(DriverLayoutName(layout), scan.stamp_ns, scan.frame_id);
  const size_t n = scan.xyz_m.size();
  CheckLength(scan.intensity, true, "intensity", n, where);
  CheckLength(scan.time_offset_ns, true, "time_offset_ns", n, where);
  CheckLength(scan.ring, true, "ring", n, where);
  CheckLength(scan.tag, true, "tag", n, where);
  // Offsets follow the stamp (it marks the start of the sweep). A sweep lasts
  // well under a second, so beyond 10 s an absolute time was passed by
  // mistake; Ouster's uint32 nanoseconds end sooner, 4.29 s after the stamp.
  const int64_t max_offset_ns =
      layout == DriverLayout::kOuster ? int64_t(std::numeric_limits<uint32_t>::max()) : kMaxOffsetS * kNsPerS;
  for (size_t i = 0; i < scan.time_offset_ns.size(); ++i) {
    const int64_t t = scan.time_offset_ns[i];
    if (t < 0 || t > max_offset_ns) {
      throw Error(where + ": point " + std::to_string(i) + " has time_offset_ns " + std::to_string(t) +
                  ", outside 0.." + std::to_string(max_offset_ns) + " for this layout");
    }
  }
  if (layout == DriverLayout::kLivoxRos2Driver) {
    for (size_t i = 0; i < scan.ring.size(); ++i) {
      if (scan.ring[i] > std::numeric_limits<uint8_t>::max()) {
        throw Error(where + ": point " + std::to_string(i) + " has ring " + std::to_string(scan.ring[i]) +
                    ", more than Livox's uint8 line holds");
      }
    }
  }
  Source source;
  source.stamp_ns = scan.stamp_ns;
  source.xyz_m = &scan.xyz_m;
  source.intensity = &scan.intensity;
  source.time_offset_ns = &scan.time_offset_ns;
  source.ring = &scan.ring;
  source.tag = &scan.tag;
  return Encode(source, SpecOf(layout), scan.stamp_ns, scan.frame_id, where);
}

EncodedCloud EncodeLabels(const LabelPoints& labels) {
  const std::string where = Where("truth label", labels.stamp_ns, labels.frame_id);
  const size_t n = labels.xyz_m.size();
  CheckLength(labels.label, false, "label", n, where);
  CheckLength(labels.tree_id, false, "tree_id", n, where);
  Source source;
  source.stamp_ns = labels.stamp_ns;
  source.xyz_m = &labels.xyz_m;
  source.label = &labels.label;
  source.tree_id = &labels.tree_id;
  return Encode(source, LabelSpec(), labels.stamp_ns, labels.frame_id, where);
}

}  // namespace forestinv::io
