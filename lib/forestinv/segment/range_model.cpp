#include "forestinv/segment/range_model.hpp"

#include <fmt/format.h>

#include <filesystem>
#include <fstream>

#include "forestinv/core/error.hpp"

namespace forestinv::segment {

const std::vector<std::string>& RangeNetClasses() {
  static const std::vector<std::string> classes{"ground", "trunk", "foliage", "other"};
  return classes;
}

nlohmann::json MetaToJson(const RangeModelMeta& m) {
  return {{"format", kRangeModelFormat},
          {"version", kRangeModelVersion},
          {"sensor", m.sensor},
          {"projection",
           {{"rows", m.spec.rows},
            {"cols", m.spec.cols},
            {"elevation_min_deg", m.spec.elevation_min_deg},
            {"elevation_max_deg", m.spec.elevation_max_deg},
            {"rows_from_ring", m.spec.rows_from_ring}}},
          {"network",
           {{"in_channels", m.shape.in_channels},
            {"num_classes", m.shape.num_classes},
            {"widths", m.shape.widths},
            {"ela", m.shape.ela}}},
          {"channels", {"x", "y", "z", "range", "intensity", "mask"}},
          {"mean", m.mean},
          {"stddev", m.stddev},
          {"classes", m.classes},
          {"training", m.training}};
}

RangeModelMeta MetaFromJson(const nlohmann::json& j, const std::string& where) {
  RangeModelMeta m;
  try {
    if (j.value("format", std::string()) != kRangeModelFormat) throw Error("not a forestinv range-image model");
    const int version = j.at("version").get<int>();
    if (version != kRangeModelVersion) {
      throw Error(fmt::format("model format version {}, this build reads version {}", version, kRangeModelVersion));
    }
    m.sensor = j.at("sensor").get<std::string>();
    const auto& p = j.at("projection");
    m.spec.rows = p.at("rows").get<int>();
    m.spec.cols = p.at("cols").get<int>();
    m.spec.elevation_min_deg = p.at("elevation_min_deg").get<double>();
    m.spec.elevation_max_deg = p.at("elevation_max_deg").get<double>();
    m.spec.rows_from_ring = p.at("rows_from_ring").get<bool>();
    const auto& n = j.at("network");
    m.shape.in_channels = n.at("in_channels").get<int>();
    m.shape.num_classes = n.at("num_classes").get<int>();
    m.shape.widths = n.at("widths").get<std::array<int, 4>>();
    m.shape.ela = n.at("ela").get<bool>();
    m.mean = j.at("mean").get<std::array<float, kRangeChannels>>();
    m.stddev = j.at("stddev").get<std::array<float, kRangeChannels>>();
    m.classes = j.at("classes").get<std::vector<std::string>>();
    m.training = j.value("training", nlohmann::json::object());
  } catch (const nlohmann::json::exception& e) {
    throw Error(where + ": bad model description: " + e.what());
  } catch (const Error& e) {
    throw Error(where + ": " + e.what());
  }
  if (m.classes != RangeNetClasses()) {
    std::string got;
    for (const auto& c : m.classes) got += (got.empty() ? "" : ", ") + c;
    throw Error(where + ": model classes are [" + got + "], this build needs [ground, trunk, foliage, other]");
  }
  if (m.shape.num_classes != static_cast<int>(m.classes.size()) || m.shape.in_channels != kRangeChannels) {
    throw Error(fmt::format("{}: model has {} inputs and {} outputs, this build needs {} and {}", where,
                            m.shape.in_channels, m.shape.num_classes, kRangeChannels, m.classes.size()));
  }
  std::string why;
  if (!m.spec.Check(&why)) throw Error(where + ": model projection " + why);
  for (int w : m.shape.widths) {
    if (w < 1 || w > 1024) throw Error(where + ": model network widths must be in 1..1024");
  }
  for (float s : m.stddev) {
    if (!(s > 0)) throw Error(where + ": model input statistics must have positive deviations");
  }
  return m;
}

}  // namespace forestinv::segment
