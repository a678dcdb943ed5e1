#include "forestinv/io/ros2_reader.hpp"

#include <functional>
#include <map>

#include "forestinv/core/error.hpp"
#include "forestinv/io/message_log_reader.hpp"
#include "forestinv/io/ros2_bag.hpp"
#include "forestinv/io/ros2_messages.hpp"

namespace forestinv::io {
namespace {

bool KnownType(const std::string& type) {
  return type == kRos2PointCloud2 || type == kRos2Imu || type == kRos2NavSatFix;
}

bool Decodable(const Ros2TopicInfo& t) { return t.serialization_format == "cdr" && KnownType(t.summary.type); }

// Topics that are never read, counted so that a user sees what was left out,
// with a hint for the common case of Livox's own message type.
void ReportUndecodable(const std::vector<Ros2TopicInfo>& topics, std::vector<std::string>* warnings) {
  std::string list;
  uint64_t messages = 0;
  bool livox = false;
  for (const auto& t : topics) {
    if (Decodable(t)) continue;
    list += (list.empty() ? "" : ", ") + t.summary.name + " [" +
            (t.summary.type.empty() ? "unknown type" : t.summary.type) +
            (KnownType(t.summary.type) ? ", " + t.serialization_format + " encoding" : "") + "] " +
            std::to_string(t.summary.message_count) + " msgs";
    messages += t.summary.message_count;
    livox = livox || t.summary.type == "livox_ros_driver2/msg/CustomMsg";
  }
  if (list.empty()) return;
  warnings->push_back("skipped " + std::to_string(messages) + " messages of types forestinv does not decode: " +
                      list);
  if (livox) {
    warnings->push_back(
        "livox_ros_driver2/msg/CustomMsg is not read: record with xfer_format 0 (sensor_msgs/msg/PointCloud2)");
  }
}

// A CDR parser's Error (no place in it) is a BadMessage.
template <class T>
std::function<T(const RawBagMessage&)> CdrParser(T (*parse)(const uint8_t*, size_t)) {
  return [parse](const RawBagMessage& m) {
    try {
      return parse(m.data, size_t(m.size));
    } catch (const Error& e) {
      throw BadMessage(e.what());
    }
  };
}

}  // namespace

std::unique_ptr<SurveyReader> OpenRos2Bag(const std::string& path, const config::InputOptions& options) {
  std::string why;
  if (!options.Check(&why)) throw Error(path + ": input." + why);
  auto backend = std::make_unique<Ros2BagBackend>(path);
  if (!backend->truncation().empty() && !options.allow_truncated) {
    throw Error(backend->truncation() + "; rerun with --allow-truncated to process the readable part");
  }
  BagCodec codec;
  codec.point_cloud2_type = kRos2PointCloud2;
  codec.imu_type = kRos2Imu;
  codec.nav_sat_fix_type = kRos2NavSatFix;
  codec.point_cloud2 = CdrParser(ParsePointCloud2Cdr);
  codec.imu = CdrParser(ParseImuCdr);
  codec.nav_sat_fix = CdrParser(ParseNavSatFixCdr);
  std::map<std::string, std::string> why_not;
  for (const auto& t : backend->TopicInfo()) {
    if (KnownType(t.summary.type) && !Decodable(t)) {
      why_not[t.summary.name] = "serialized as " + t.serialization_format + ", not cdr";
    }
  }
  codec.undecodable = [why_not](const std::string& topic) {
    const auto it = why_not.find(topic);
    return it == why_not.end() ? std::string() : it->second;
  };
  LogSummary seed;
  seed.path = backend->path();
  seed.format = backend->format();
  seed.size_bytes = backend->size_bytes();
  seed.warnings = backend->notes();
  ReportUndecodable(backend->TopicInfo(), &seed.warnings);
  const std::string truncation = backend->truncation();
  return MakeMessageLogReader(options, std::move(backend), std::move(codec), std::move(seed), truncation);
}

}  // namespace forestinv::io
