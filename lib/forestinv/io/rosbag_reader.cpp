#include "forestinv/io/rosbag_reader.hpp"

#include <rosbag/bag.h>
#include <rosbag/view.h>
#include <sensor_msgs/Imu.h>
#include <sensor_msgs/NavSatFix.h>
#include <sensor_msgs/PointCloud2.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <map>
#include <optional>
#include <set>

#include "forestinv/core/error.hpp"
#include "forestinv/io/bag_scanner.hpp"
#include "forestinv/io/imu_units.hpp"
#include "forestinv/io/pointcloud2_decode.hpp"

namespace forestinv::io {
namespace {

namespace ser = ros::serialization;

constexpr const char* kPointCloud2 = "sensor_msgs/PointCloud2";
constexpr const char* kImu = "sensor_msgs/Imu";
constexpr const char* kNavSatFix = "sensor_msgs/NavSatFix";
// The IMU unit is judged on the first seconds, when a survey usually starts at rest.
constexpr int64_t kImuProbeNs = 2'000'000'000;
// Drivers stamp a sweep at its start and publish it at its end, so a scan can
// arrive up to a sweep after IMU samples with later stamps. Messages are held
// this long (in header time) and released in header-stamp order.
constexpr int64_t kReorderWindowNs = 1'000'000'000;

struct RawMessage {
  const std::string* topic = nullptr;
  int64_t receive_ns = 0;
  const uint8_t* data = nullptr;
  uint32_t size = 0;
};

// Where serialized messages come from: rosbag's index, or the linear scanner.
class Backend {
 public:
  virtual ~Backend() = default;
  virtual std::vector<TopicSummary> Topics() = 0;
  virtual std::vector<std::string> Compressions() = 0;
  // (Re)starts a receive-time ordered stream over `topics`.
  virtual void Start(const std::vector<std::string>& topics) = 0;
  virtual bool Next(RawMessage* m) = 0;
};

class IndexedBackend : public Backend {
 public:
  IndexedBackend(const std::string& path, const BagFileHead& head) : path_(path), head_(head) {
    bag_.open(path, rosbag::bagmode::Read);
  }
  std::vector<TopicSummary> Topics() override {
    std::vector<TopicSummary> topics;
    rosbag::View all(bag_);
    std::set<std::string> seen;
    for (const rosbag::ConnectionInfo* c : all.getConnections()) {
      if (!seen.insert(c->topic).second) continue;
      rosbag::View view(bag_, rosbag::TopicQuery(c->topic));
      TopicSummary t{c->topic, c->datatype, view.size(), 0, 0};
      if (t.message_count > 0) {
        t.first_stamp_ns = int64_t(view.getBeginTime().toNSec());
        t.last_stamp_ns = int64_t(view.getEndTime().toNSec());
      }
      topics.push_back(t);
    }
    return topics;
  }
  std::vector<std::string> Compressions() override { return ReadChunkCompressions(path_, head_); }
  void Start(const std::vector<std::string>& topics) override {
    view_ = std::make_unique<rosbag::View>(bag_, rosbag::TopicQuery(topics));
    it_ = view_->begin();
  }
  bool Next(RawMessage* m) override {
    if (!view_ || it_ == view_->end()) return false;
    const rosbag::MessageInstance& instance = *it_;
    buffer_.resize(instance.size());
    ser::OStream out(buffer_.data(), uint32_t(buffer_.size()));
    instance.write(out);
    *m = RawMessage{&instance.getTopic(), int64_t(instance.getTime().toNSec()), buffer_.data(),
                    uint32_t(buffer_.size())};
    ++it_;
    return true;
  }

 private:
  std::string path_;
  BagFileHead head_;
  rosbag::Bag bag_;
  std::unique_ptr<rosbag::View> view_;
  rosbag::View::iterator it_;
  std::vector<uint8_t> buffer_;
};

class ScannedBackend : public Backend {
 public:
  explicit ScannedBackend(const std::string& path) : scanner_(path) {}
  const BagScanner& scanner() const { return scanner_; }
  std::vector<TopicSummary> Topics() override {
    std::vector<TopicSummary> topics;
    std::map<std::string, size_t> index;
    for (const auto& c : scanner_.connections()) {
      if (index.emplace(c.topic, topics.size()).second) topics.push_back({c.topic, c.type, 0, 0, 0});
    }
    for (const auto& e : scanner_.entries()) {
      TopicSummary& t = topics[index[scanner_.FindConnection(e.connection_id)->topic]];
      if (t.message_count++ == 0) t.first_stamp_ns = e.time_ns;
      t.last_stamp_ns = e.time_ns;
    }
    return topics;
  }
  std::vector<std::string> Compressions() override { return scanner_.chunk_compressions(); }
  void Start(const std::vector<std::string>& topics) override {
    wanted_.clear();
    for (const auto& c : scanner_.connections()) {
      for (const auto& t : topics) {
        if (c.topic == t) wanted_.insert(c.id);
      }
    }
    next_ = 0;
  }
  bool Next(RawMessage* m) override {
    const auto& entries = scanner_.entries();
    while (next_ < entries.size() && wanted_.count(entries[next_].connection_id) == 0) ++next_;
    if (next_ >= entries.size()) return false;
    const BagScanner::Entry& e = entries[next_++];
    const auto bytes = scanner_.Read(e);
    *m = RawMessage{&scanner_.FindConnection(e.connection_id)->topic, e.time_ns, bytes.first, bytes.second};
    return true;
  }

 private:
  BagScanner scanner_;
  std::set<uint32_t> wanted_;
  size_t next_ = 0;
};

// IStream only reads, but its constructor takes a mutable pointer.
ser::IStream StreamOf(const RawMessage& m) { return ser::IStream(const_cast<uint8_t*>(m.data), m.size); }

RawPointCloud2 ParsePointCloud2(const RawMessage& m) {
  ser::IStream s = StreamOf(m);
  std_msgs::Header header;
  std::vector<sensor_msgs::PointField> fields;
  uint8_t is_bigendian = 0;
  uint32_t data_size = 0;
  RawPointCloud2 c;
  s.next(header);
  s.next(c.height);
  s.next(c.width);
  s.next(fields);
  s.next(is_bigendian);
  s.next(c.point_step);
  s.next(c.row_step);
  s.next(data_size);
  // The point data is used in place, not copied.
  c.data = s.advance(data_size);
  c.data_size = data_size;
  c.stamp_ns = int64_t(header.stamp.toNSec());
  c.frame_id = header.frame_id;
  c.is_bigendian = is_bigendian != 0;
  for (const auto& f : fields) c.fields.push_back({f.name, f.offset, f.datatype, f.count});
  return c;
}

std::string TopicList(const std::vector<TopicSummary>& topics) {
  std::string s;
  for (const auto& t : topics) s += (s.empty() ? "" : ", ") + t.name + " [" + t.type + "]";
  return s.empty() ? "none" : s;
}

class RosbagReader : public SurveyReader {
 public:
  RosbagReader(const std::string& path, uint64_t size_bytes, const config::InputOptions& options,
               std::unique_ptr<Backend> backend, const std::string& truncation)
      : options_(options), backend_(std::move(backend)) {
    summary_.path = path;
    summary_.format = "ROS1 bag v2.0";
    summary_.size_bytes = size_bytes;
    summary_.topics = backend_->Topics();
    summary_.compression = CompressionSummary(backend_->Compressions());
    bool any = false;
    for (const auto& t : summary_.topics) {
      if (t.message_count == 0) continue;
      summary_.start_ns = any ? std::min(summary_.start_ns, t.first_stamp_ns) : t.first_stamp_ns;
      summary_.end_ns = any ? std::max(summary_.end_ns, t.last_stamp_ns) : t.last_stamp_ns;
      any = true;
    }
    if (!truncation.empty()) {
      stats_.truncated = true;
      stats_.truncation = truncation;
      summary_.warnings.push_back(truncation);
    }
    summary_.lidar_topic = ChooseTopic(kPointCloud2, options.lidar_topic, "lidar");
    summary_.imu_topic = ChooseTopic(kImu, options.imu_topic, "imu");
    summary_.gnss_topic = ChooseTopic(kNavSatFix, options.gnss_topic, "gnss");
    if (summary_.lidar_topic.empty() && options.lidar_topic != "none" && problem_.empty()) {
      summary_.warnings.push_back(
          "no sensor_msgs/PointCloud2 topic: nothing to map (topics: " + TopicList(summary_.topics) + ")");
    }
    if (!summary_.lidar_topic.empty()) InspectFirstScan();
    if (!summary_.imu_topic.empty()) InspectImu();
    CheckClocks();
    std::vector<std::string> topics;
    for (const auto* t : {&summary_.lidar_topic, &summary_.imu_topic, &summary_.gnss_topic}) {
      if (!t->empty()) topics.push_back(*t);
    }
    backend_->Start(topics);
  }

  const LogSummary& Summary() const override { return summary_; }
  const ReadStats& Stats() const override { return stats_; }

  bool Next(LogMessage* message) override {
    if (!problem_.empty()) throw Error(problem_);
    if (summary_.lidar_topic.empty() && options_.lidar_topic != "none") {
      throw Error(summary_.path +
                  ": no sensor_msgs/PointCloud2 topic (topics: " + TopicList(summary_.topics) + ")");
    }
    while (!exhausted_ &&
           (pending_.empty() || pending_.begin()->first.first > newest_ns_ - kReorderWindowNs)) {
      exhausted_ = !Pull();
    }
    if (pending_.empty()) return false;
    auto node = pending_.extract(pending_.begin());
    *message = std::move(node.mapped());
    switch (message->kind) {
      case LogMessage::Kind::kScan:
        ++stats_.scans;
        break;
      case LogMessage::Kind::kImu:
        ++stats_.imu_samples;
        break;
      case LogMessage::Kind::kGnss:
        ++stats_.gnss_fixes;
        break;
    }
    return true;
  }

 private:
  // The topic `run` uses for `type`, or "" (disabled or absent). Ambiguity and
  // bad overrides become the deferred problem_ and a warning.
  std::string ChooseTopic(const char* type, const std::string& requested, const char* kind) {
    if (requested == "none") return "";
    const std::string option = std::string("input.") + kind + "_topic";
    const std::string flag = std::string("--") + kind + "-topic";
    std::string problem, chosen;
    std::vector<std::string> candidates;
    for (const auto& t : summary_.topics) {
      if (t.type == type) candidates.push_back(t.name);
      if (!requested.empty() && t.name == requested) {
        chosen = requested;
        if (t.type != type) problem = option + " = " + requested + " is a " + t.type + ", not a " + type;
      }
    }
    if (!requested.empty() && chosen.empty()) {
      problem = option + " = " + requested + ": no such topic (topics: " + TopicList(summary_.topics) + ")";
    } else if (requested.empty() && candidates.size() == 1) {
      chosen = candidates.front();
    } else if (requested.empty() && candidates.size() > 1) {
      problem = "several " + std::string(type) + " topics (";
      for (size_t i = 0; i < candidates.size(); ++i) problem += (i ? ", " : "") + candidates[i];
      problem += "); choose one with " + flag + " or " + option;
    }
    if (!problem.empty()) {
      problem = summary_.path + ": " + problem;
      summary_.warnings.push_back(problem);
      if (problem_.empty()) problem_ = problem;
      return "";
    }
    return chosen;
  }

  PointCloud2DecodeOptions DecodeOptions() const {
    PointCloud2DecodeOptions o;
    o.point_time = options_.point_time;
    o.min_range_m = options_.min_range_m;
    o.time_layout = time_layout_;
    return o;
  }

  void InspectFirstScan() {
    backend_->Start({summary_.lidar_topic});
    RawMessage m;
    if (!backend_->Next(&m)) return;
    try {
      const RawPointCloud2 raw = ParsePointCloud2(m);
      for (const auto& f : raw.fields) {
        summary_.point_fields.push_back(
            {f.name, std::string(PointFieldCodeName(f.datatype)) +
                         (f.count > 1 ? "[" + std::to_string(f.count) + "]" : "")});
      }
      first_scan_stamp_ns_ = raw.stamp_ns;
      const PointCloud2DecodeResult r = DecodePointCloud2(raw, DecodeOptions(), Where(m, 1, raw.stamp_ns));
      summary_.point_time_convention = r.time.description;
      if (!r.time.warning.empty()) summary_.warnings.push_back(r.time.warning);
      if (!r.time.present && options_.point_time != "none") {
        summary_.warnings.push_back("NO PER-POINT TIME in " + summary_.lidar_topic + " (" +
                                    r.time.description +
                                    "): scans cannot be deskewed, so motion "
                                    "during each sweep will smear the map");
      }
    } catch (const std::exception& e) {
      // Reported here for info; Next() meets the same scan and throws.
      summary_.warnings.push_back(e.what());
    }
  }

  void InspectImu() {
    backend_->Start({summary_.imu_topic});
    std::vector<Eigen::Vector3d> accel, gyro;
    RawMessage m;
    int64_t first_ns = 0;
    try {
      while (backend_->Next(&m)) {
        if (accel.empty()) first_ns = m.receive_ns;
        if (m.receive_ns - first_ns > kImuProbeNs) break;
        sensor_msgs::Imu imu;
        ser::IStream s = StreamOf(m);
        ser::deserialize(s, imu);
        if (accel.empty()) first_imu_stamp_ns_ = int64_t(imu.header.stamp.toNSec());
        accel.emplace_back(imu.linear_acceleration.x, imu.linear_acceleration.y, imu.linear_acceleration.z);
        gyro.emplace_back(imu.angular_velocity.x, imu.angular_velocity.y, imu.angular_velocity.z);
      }
      const AccelUnitResult r =
          DetectAccelUnit(accel, gyro, options_.imu_accel_unit, summary_.path + ": " + summary_.imu_topic);
      accel_to_ms2_ = AccelUnitToMs2(r.unit);
      summary_.imu_accel_unit = AccelUnitName(r.unit);
      summary_.imu_gravity_norm = r.gravity_norm;
    } catch (const std::exception& e) {
      const std::string what = dynamic_cast<const Error*>(&e)
                                   ? e.what()
                                   : summary_.path + ": " + summary_.imu_topic + ": " + e.what();
      summary_.warnings.push_back(what);
      if (problem_.empty()) problem_ = what;
    }
  }

  // A LiDAR stamping with its own clock (time since boot, or PTP without a
  // grandmaster) puts its scans far from the IMU samples; odometry then finds
  // no IMU for any scan. Seconds apart is already wrong; say so up front.
  void CheckClocks() {
    if (!first_scan_stamp_ns_ || !first_imu_stamp_ns_) return;
    const double apart_s =
        (*first_scan_stamp_ns_ + std::llround(options_.lidar_time_offset_s * 1e9) - *first_imu_stamp_ns_) *
        1e-9;
    if (std::abs(apart_s) <= 1.0) return;
    char buf[96];
    std::snprintf(buf, sizeof(buf), "%.3f s", apart_s);
    summary_.warnings.push_back("the first scan's header stamp is " + std::string(buf) +
                                " from the first IMU sample's: the LiDAR and IMU clocks differ; set "
                                "input.lidar_time_offset_s");
  }

  std::string Where(const RawMessage& m, uint64_t index, int64_t stamp_ns) const {
    char buf[160];
    std::snprintf(buf, sizeof(buf), " message %llu at %.3f s into the bag (header stamp %.9f s)",
                  static_cast<unsigned long long>(index), (m.receive_ns - summary_.start_ns) * 1e-9,
                  stamp_ns * 1e-9);
    return summary_.path + ": " + *m.topic + buf;
  }

  // Per topic: the header stamp of the previous message, for the order and gap checks.
  struct TopicState {
    uint64_t count = 0;
    int64_t last_stamp_ns = 0;
  };

  // Checks the order of header stamps on one topic; returns the message index.
  uint64_t CheckOrder(const RawMessage& m, int64_t stamp_ns, bool is_imu) {
    TopicState& t = topic_state_[*m.topic];
    const uint64_t index = ++t.count;
    if (index > 1 && stamp_ns < t.last_stamp_ns) {
      throw Error(Where(m, index, stamp_ns) + ": header stamp goes backwards by " +
                  std::to_string((t.last_stamp_ns - stamp_ns) * 1e-9) + " s");
    }
    if (is_imu && index > 1 && (stamp_ns - t.last_stamp_ns) * 1e-9 > options_.max_imu_gap_s) {
      throw Error(Where(m, index, stamp_ns) + ": IMU gap of " +
                  std::to_string((stamp_ns - t.last_stamp_ns) * 1e-9) +
                  " s exceeds input.max_imu_gap_s = " + std::to_string(options_.max_imu_gap_s));
    }
    t.last_stamp_ns = stamp_ns;
    return index;
  }

  // Decodes and checks one message into pending_; false at the end of the bag.
  bool Pull() {
    RawMessage m;
    if (!backend_->Next(&m)) return false;
    LogMessage out;
    try {
      if (*m.topic == summary_.lidar_topic) {
        if (!PullScan(m, &out)) return true;
      } else if (*m.topic == summary_.imu_topic) {
        sensor_msgs::Imu imu;
        ser::IStream s = StreamOf(m);
        ser::deserialize(s, imu);
        out.kind = LogMessage::Kind::kImu;
        out.stamp_ns = out.imu.stamp_ns = int64_t(imu.header.stamp.toNSec());
        CheckOrder(m, out.stamp_ns, true);
        out.imu.gyro_rad_s << imu.angular_velocity.x, imu.angular_velocity.y, imu.angular_velocity.z;
        out.imu.accel_m_s2 << imu.linear_acceleration.x, imu.linear_acceleration.y, imu.linear_acceleration.z;
        out.imu.accel_m_s2 *= accel_to_ms2_;
        // REP 145: orientation_covariance[0] = -1 means no orientation estimate.
        out.imu.has_orientation = imu.orientation_covariance[0] != -1.0;
        out.imu.orientation_xyzw << imu.orientation.x, imu.orientation.y, imu.orientation.z,
            imu.orientation.w;
      } else {
        sensor_msgs::NavSatFix fix;
        ser::IStream s = StreamOf(m);
        ser::deserialize(s, fix);
        out.kind = LogMessage::Kind::kGnss;
        out.stamp_ns = out.gnss.stamp_ns = int64_t(fix.header.stamp.toNSec());
        CheckOrder(m, out.stamp_ns, false);
        out.gnss.latitude_deg = fix.latitude;
        out.gnss.longitude_deg = fix.longitude;
        out.gnss.altitude_m = fix.altitude;
        out.gnss.status = fix.status.status;
        out.gnss.position_variance_m2 << fix.position_covariance[0], fix.position_covariance[4],
            fix.position_covariance[8];
      }
    } catch (const ser::StreamOverrunException& e) {
      throw Error(Where(m, topic_state_[*m.topic].count + 1, 0) + ": message cut short (" + e.what() + ")");
    }
    newest_ns_ = std::max(newest_ns_, out.stamp_ns);
    pending_.emplace(std::make_pair(out.stamp_ns, sequence_++), std::move(out));
    return true;
  }

  // False when the scan is skipped (empty and skip_empty_scans).
  bool PullScan(const RawMessage& m, LogMessage* out) {
    const RawPointCloud2 raw = ParsePointCloud2(m);
    const uint64_t index = CheckOrder(m, raw.stamp_ns, false);
    const std::string where = Where(m, index, raw.stamp_ns);
    PointCloud2DecodeResult r = DecodePointCloud2(raw, DecodeOptions(), where);
    if (!time_layout_ && r.time.present) time_layout_ = r.time;
    stats_.dropped_invalid_points += r.scan.dropped_invalid;
    stats_.dropped_near_points += r.dropped_near;
    if (r.scan.cloud.empty()) {
      if (!options_.skip_empty_scans) {
        throw Error(where + ": scan has no valid points (" + std::to_string(raw.width * raw.height) +
                    " points, " + std::to_string(r.scan.dropped_invalid) + " NaN/inf, " +
                    std::to_string(r.dropped_near) +
                    " closer than input.min_range_m); set "
                    "input.skip_empty_scans to skip such scans");
      }
      ++stats_.skipped_empty_scans;
      return false;
    }
    out->kind = LogMessage::Kind::kScan;
    out->scan = std::move(r.scan);
    out->scan.stamp_ns += std::llround(options_.lidar_time_offset_s * 1e9);
    out->stamp_ns = out->scan.stamp_ns;
    return true;
  }

  config::InputOptions options_;
  std::unique_ptr<Backend> backend_;
  LogSummary summary_;
  ReadStats stats_;
  std::string problem_;  // thrown by Next(): the bag cannot be processed as configured
  double accel_to_ms2_ = 1.0;
  std::optional<PointTimeLayout> time_layout_;
  std::optional<int64_t> first_scan_stamp_ns_, first_imu_stamp_ns_;
  std::map<std::string, TopicState> topic_state_;
  // Decoded messages waiting for release, keyed by (stamp, arrival) so equal
  // stamps keep their bag order.
  std::map<std::pair<int64_t, uint64_t>, LogMessage> pending_;
  int64_t newest_ns_ = std::numeric_limits<int64_t>::min() / 2;
  uint64_t sequence_ = 0;
  bool exhausted_ = false;
};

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
  if (head.IndexInFile()) {
    try {
      return std::make_unique<RosbagReader>(path, head.file_size, options,
                                            std::make_unique<IndexedBackend>(path, head), "");
    } catch (const rosbag::BagException&) {
      // The header points at an index that is not (all) there: cut short.
    }
  }
  auto backend = std::make_unique<ScannedBackend>(path);
  const BagScanner& scanner = backend->scanner();
  const auto& entries = scanner.entries();
  char buf[200];
  std::snprintf(buf, sizeof(buf), "readable up to byte %llu of %llu (%zu messages in %.1f s)",
                static_cast<unsigned long long>(scanner.readable_bytes()),
                static_cast<unsigned long long>(scanner.file_bytes()), entries.size(),
                entries.empty() ? 0.0 : (entries.back().time_ns - entries.front().time_ns) * 1e-9);
  if (!options.allow_truncated) {
    throw Error(path + ": truncated bag: " + buf +
                "; rerun with --allow-truncated to process the readable part");
  }
  return std::make_unique<RosbagReader>(path, head.file_size, options, std::move(backend),
                                        std::string("truncated bag: ") + buf);
}

}  // namespace forestinv::io
