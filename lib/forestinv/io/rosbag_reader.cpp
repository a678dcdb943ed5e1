#include "forestinv/io/rosbag_reader.hpp"

#include <ros/serialization.h>
#include <rosbag/exceptions.h>

#include <cstdio>
#include <filesystem>

#include "forestinv/core/error.hpp"
#include "forestinv/io/bag_scanner.hpp"
#include "forestinv/io/message_log_reader.hpp"
#include "forestinv/io/rosbag_backend.hpp"
#include "forestinv/io/rosbag_messages.hpp"

namespace forestinv::io {
namespace {

namespace ser = ros::serialization;

// A message cut short (its declared lengths run past its bytes) is a BadMessage.
template <class Parse>
auto CutShortIsBad(Parse parse) {
  return [parse](const RawBagMessage& m) {
    // No message of these types is empty; the codec would advance from a null pointer.
    if (m.size == 0) throw BadMessage("message cut short (0 bytes)");
    try {
      return parse(m);
    } catch (const ser::StreamOverrunException& e) {
      throw BadMessage(std::string("message cut short (") + e.what() + ")");
    }
  };
}

std::unique_ptr<SurveyReader> MakeReader(const std::string& path, uint64_t size_bytes,
                                         const config::InputOptions& options, std::unique_ptr<BagBackend> backend,
                                         const std::string& truncation) {
  BagCodec codec;
  codec.point_cloud2_type = "sensor_msgs/PointCloud2";
  codec.imu_type = "sensor_msgs/Imu";
  codec.nav_sat_fix_type = "sensor_msgs/NavSatFix";
  codec.point_cloud2 = CutShortIsBad([](const RawBagMessage& m) { return ParsePointCloud2(m); });
  codec.imu = CutShortIsBad([](const RawBagMessage& m) { return ParseImu(m); });
  codec.nav_sat_fix = CutShortIsBad([](const RawBagMessage& m) { return ParseNavSatFix(m); });
  LogSummary seed;
  seed.path = path;
  seed.format = "ROS1 bag v2.0";
  seed.size_bytes = size_bytes;
  if (!truncation.empty()) seed.warnings.push_back(truncation);
  return MakeMessageLogReader(options, std::move(backend), std::move(codec), std::move(seed), truncation);
}

}  // namespace

bool IsRosbag(const std::string& path) {
  std::error_code ec;
  return std::filesystem::is_regular_file(path, ec) && ReadBagFileHead(path).is_bag;
}

std::unique_ptr<SurveyReader> OpenRosbag(const std::string& path, const config::InputOptions& options) {
  std::string why;
  if (!options.Check(&why)) throw Error(path + ": input." + why);
  const BagFileHead head = ReadBagFileHead(path);
  if (!head.is_bag) {
    throw Error(path + ": not a ROS1 bag (" +
                (head.file_size == 0 ? std::string("empty file") : "starts with \"" + head.magic + "\"") +
                ", expected \"#ROSBAG V2.0\")");
  }
  // The index, when the header points at one that holds together; else the
  // records themselves, read linearly.
  std::string index_problem = head.IndexInFile() ? IndexProblem(path, head) : "";
  if (head.IndexInFile() && index_problem.empty()) {
    try {
      return MakeReader(path, head.file_size, options, OpenIndexedBagBackend(path, head), "");
    } catch (const rosbag::BagException& e) {
      index_problem = e.what();  // an index that is not (all) there: cut short
    }
  }
  auto backend = std::make_unique<ScannedBagBackend>(path);
  const BagScanner& scanner = backend->scanner();
  const auto& entries = scanner.entries();
  char buf[200];
  std::snprintf(buf, sizeof(buf), "readable up to byte %llu of %llu (%zu messages in %.1f s)",
                static_cast<unsigned long long>(scanner.readable_bytes()),
                static_cast<unsigned long long>(scanner.file_bytes()), entries.size(),
                entries.empty() ? 0.0 : (entries.back().time_ns - entries.front().time_ns) * 1e-9);
  const std::string why_not_indexed =
      index_problem.empty() ? std::string() : ", its index unusable (" + index_problem + ")";
  if (!options.allow_truncated) {
    throw Error(path + ": truncated bag: " + buf + why_not_indexed +
                "; rerun with --allow-truncated to process the readable part");
  }
  return MakeReader(path, head.file_size, options, std::move(backend),
                    std::string("truncated bag: ") + buf + why_not_indexed);
}

}  // namespace forestinv::io
