#include "forestinv/io/point_time_detect.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include "forestinv/core/error.hpp"
#include "forestinv/io/pointcloud2_fields.hpp"

namespace forestinv::io {
namespace {

// A sweep of a spinning or Livox LiDAR lasts 0.05-0.2 s; these bounds accept
// 2-20 Hz sensors while being narrower than the factor of 1000 between time
// units, so at most one unit makes the span of a sweep plausible.
constexpr double kMinSweepS = 1e-3;
constexpr double kMaxSweepS = 0.5;
// Relative times stay within about one sweep of the header stamp (which may
// mark the start or the end of the sweep).
constexpr double kMaxRelativeS = 1.0;
// Absolute point times on the header's clock lie within a few seconds of it;
// further away they are on the sensor's own clock.
constexpr double kMaxStampGapS = 5.0;

struct Convention {
  const char* name;
  const char* field;
  double seconds_per_unit;  // what the driver documents
  PointTimeLayout::Reference reference;
};
constexpr Convention kConventions[] = {
    {"velodyne", "time", 1.0, PointTimeLayout::Reference::kRelative},
    {"ouster", "t", 1e-9, PointTimeLayout::Reference::kRelative},
    {"livox", "timestamp", 1e-9, PointTimeLayout::Reference::kAbsolute},
    {"hesai", "timestamp", 1.0, PointTimeLayout::Reference::kAbsolute},
};

const Convention* ConventionNamed(const std::string& name) {
  for (const auto& c : kConventions) {
    if (name == c.name) return &c;
  }
  return nullptr;
}

// By field name; Livox and Hesai both call it `timestamp`, and only Livox has
// `line` and `tag`.
const Convention* GuessConvention(const RawPointCloud2& cloud) {
  if (FindRawField(cloud, "t")) return ConventionNamed("ouster");
  if (FindRawField(cloud, "time")) return ConventionNamed("velodyne");
  if (FindRawField(cloud, "timestamp")) {
    return ConventionNamed(FindRawField(cloud, "line") || FindRawField(cloud, "tag") ? "livox" : "hesai");
  }
  return nullptr;
}

const char* UnitName(double seconds_per_unit) {
  if (seconds_per_unit == 1.0) return "seconds";
  if (seconds_per_unit == 1e-3) return "milliseconds";
  if (seconds_per_unit == 1e-6) return "microseconds";
  return "nanoseconds";
}

struct Interpretation {
  double seconds_per_unit = 1;
  PointTimeLayout::Reference reference = PointTimeLayout::Reference::kRelative;
};

// Which unit and reference make the values a plausible sweep. False when no
// unit does (constant or wildly spread values).
bool Detect(double lo, double hi, int64_t stamp_ns, const Interpretation& nominal, Interpretation* seen) {
  using Ref = PointTimeLayout::Reference;
  const double stamp_s = stamp_ns * 1e-9;
  std::vector<Interpretation> fits, sensor;
  for (const double u : {1.0, 1e-3, 1e-6, 1e-9}) {
    const double span_s = (hi - lo) * u;
    if (!(span_s >= kMinSweepS && span_s <= kMaxSweepS)) continue;
    const bool relative = std::max(std::abs(lo), std::abs(hi)) * u <= kMaxRelativeS;
    const bool absolute = std::abs(lo * u - stamp_s) <= kMaxStampGapS;
    if (relative) fits.push_back({u, Ref::kRelative});
    if (absolute) fits.push_back({u, Ref::kAbsolute});
    if (!relative && !absolute) sensor.push_back({u, Ref::kSensorClock});
  }
  const Interpretation* best = nullptr;
  for (const auto& f : fits) {
    if (!best && f.seconds_per_unit == nominal.seconds_per_unit && f.reference == nominal.reference)
      best = &f;
  }
  for (const auto& f : fits) {
    if (!best && f.reference == nominal.reference) best = &f;
  }
  if (!best && !fits.empty()) best = &fits.front();
  if (!best && !sensor.empty()) best = &sensor.front();
  if (best) *seen = *best;
  return best != nullptr;
}

std::string Describe(const PointTimeLayout& t, int64_t stamp_ns, double lo) {
  std::ostringstream s;
  s << t.convention << ": field " << t.field << ' ' << PointFieldCodeName(t.datatype) << ", ";
  switch (t.reference) {
    case PointTimeLayout::Reference::kRelative:
      s << UnitName(t.seconds_per_unit) << " relative to the header stamp";
      break;
    case PointTimeLayout::Reference::kAbsolute:
      s << "absolute " << UnitName(t.seconds_per_unit) << " on the header stamp's clock";
      break;
    case PointTimeLayout::Reference::kSensorClock:
      s << UnitName(t.seconds_per_unit) << " on the sensor clock ("
        << std::abs(lo * t.seconds_per_unit - stamp_ns * 1e-9)
        << " s from the header stamp), offsets taken from the earliest point";
      break;
  }
  return s.str();
}

}  // namespace

const RawPointField* FindPointTimeField(const RawPointCloud2& cloud, const PointCloud2DecodeOptions& options) {
  if (options.point_time == "none") return nullptr;
  const Convention* c =
      options.time_layout && options.time_layout->present
          ? ConventionNamed(options.time_layout->convention)
          : (options.point_time == "auto" ? GuessConvention(cloud) : ConventionNamed(options.point_time));
  return c != nullptr ? FindRawField(cloud, c->field) : nullptr;
}

// Chooses the time field and how to read it, from the options, an earlier
// scan's layout, the field names and the values.
PointTimeLayout ChooseTimeLayout(const RawPointCloud2& cloud, const PointCloud2DecodeOptions& options,
                                 const std::vector<double>& raw, const std::string& where) {
  PointTimeLayout none;
  none.convention = "none";
  if (options.point_time == "none") {
    none.description = "none: per-point time ignored (input.point_time = none)";
    return none;
  }
  if (options.time_layout && options.time_layout->present) {
    const RawPointField* f = FindRawField(cloud, options.time_layout->field);
    if (f != nullptr && f->datatype == options.time_layout->datatype) return *options.time_layout;
  }
  const bool forced = options.point_time != "auto";
  const Convention* c = forced ? ConventionNamed(options.point_time) : GuessConvention(cloud);
  if (forced && c == nullptr) {
    throw Error(where + ": unknown input.point_time '" + options.point_time + "'");
  }
  if (c == nullptr) {
    none.description = "none: no per-point time field (fields: " + RawFieldNames(cloud) + ")";
    return none;
  }
  const RawPointField* f = FindRawField(cloud, c->field);
  if (f == nullptr) {
    throw Error(where + ": input.point_time = " + options.point_time + " but the cloud has no field '" +
                c->field + "' (fields: " + RawFieldNames(cloud) + ")");
  }
  PointTimeLayout t;
  t.present = true;
  t.convention = c->name;
  t.field = f->name;
  t.datatype = f->datatype;
  const Interpretation nominal{c->seconds_per_unit, c->reference};
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (const double v : raw) lo = std::min(lo, v), hi = std::max(hi, v);
  Interpretation seen;
  const bool detected = !raw.empty() && Detect(lo, hi, cloud.stamp_ns, nominal, &seen);
  std::ostringstream values;
  values << "values " << lo << " to " << hi;
  if (forced) {
    t.seconds_per_unit = nominal.seconds_per_unit;
    t.reference = nominal.reference;
    t.description = Describe(t, cloud.stamp_ns, lo) + " (forced by input.point_time)";
    if (detected &&
        (seen.seconds_per_unit != nominal.seconds_per_unit || seen.reference != nominal.reference)) {
      PointTimeLayout other = t;
      other.seconds_per_unit = seen.seconds_per_unit;
      other.reference = seen.reference;
      t.warning = "per-point time forced to " + t.description + ", but its " + values.str() + " look like " +
                  Describe(other, cloud.stamp_ns, lo);
    }
    return t;
  }
  if (!detected) {
    none.warning = std::string("field ") + f->name + " does not look like per-point time (" + values.str() +
                   "; a sweep should span " + "1 ms to 0.5 s): ignored";
    none.description = "none: field " + t.field + " unusable (" + values.str() + ")";
    return none;
  }
  t.seconds_per_unit = seen.seconds_per_unit;
  t.reference = seen.reference;
  t.description = Describe(t, cloud.stamp_ns, lo);
  if (seen.seconds_per_unit != nominal.seconds_per_unit || seen.reference != nominal.reference) {
    t.description += " (from the values, not the name: " + values.str() + ")";
  }
  if (t.reference == PointTimeLayout::Reference::kSensorClock) {
    t.warning =
        "per-point time is not on the header stamp's clock; assuming the header stamp "
        "marks the earliest point: " +
        t.description;
  }
  return t;
}

}  // namespace forestinv::io
