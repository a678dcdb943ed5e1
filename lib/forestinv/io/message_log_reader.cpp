#include "forestinv/io/message_log_reader.hpp"

#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <optional>
#include <utility>
#include <vector>

#include "forestinv/core/error.hpp"
#include "forestinv/io/bag_scanner.hpp"
#include "forestinv/io/imu_units.hpp"

namespace forestinv::io {
namespace {

// The IMU unit is judged on the first seconds, when a survey usually starts at rest.
constexpr int64_t kImuProbeNs = 2'000'000'000;
// Drivers stamp a sweep at its start and publish it at its end, so a scan can
// arrive up to a sweep after IMU samples with later stamps. Messages are held
// this long (in header time) and released in header-stamp order.
constexpr int64_t kReorderWindowNs = 1'000'000'000;

std::string TopicList(const std::vector<TopicSummary>& topics) {
  std::string s;
  for (const auto& t : topics) s += (s.empty() ? "" : ", ") + t.name + " [" + t.type + "]";
  return s.empty() ? "none" : s;
}

class MessageLogReader : public SurveyReader {
 public:
  MessageLogReader(const config::InputOptions& options, std::unique_ptr<BagBackend> backend, BagCodec codec,
                   LogSummary seed, const std::string& truncation)
      : options_(options), backend_(std::move(backend)), codec_(std::move(codec)), summary_(std::move(seed)) {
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
    }
    summary_.lidar_topic = ChooseTopic(codec_.point_cloud2_type, options.lidar_topic, "lidar");
    summary_.imu_topic = ChooseTopic(codec_.imu_type, options.imu_topic, "imu");
    summary_.gnss_topic = ChooseTopic(codec_.nav_sat_fix_type, options.gnss_topic, "gnss");
    if (summary_.lidar_topic.empty() && options.lidar_topic != "none" && problem_.empty()) {
      summary_.warnings.push_back("no " + codec_.point_cloud2_type +
                                  " topic: nothing to map (topics: " + TopicList(summary_.topics) + ")");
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
      throw Error(summary_.path + ": no " + codec_.point_cloud2_type + " topic (topics: " +
                  TopicList(summary_.topics) + ")");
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
  std::string Undecodable(const std::string& topic) const {
    return codec_.undecodable ? codec_.undecodable(topic) : std::string();
  }

  // The topic `run` uses for `type`, or "" (disabled or absent). Ambiguity and
  // bad overrides become the deferred problem_ and a warning.
  std::string ChooseTopic(const std::string& type, const std::string& requested, const char* kind) {
    if (requested == "none") return "";
    const std::string option = std::string("input.") + kind + "_topic";
    const std::string flag = std::string("--") + kind + "-topic";
    std::string problem, chosen;
    std::vector<std::string> candidates;
    for (const auto& t : summary_.topics) {
      if (t.type == type && Undecodable(t.name).empty()) candidates.push_back(t.name);
      if (!requested.empty() && t.name == requested) {
        chosen = requested;
        if (t.type != type) {
          problem = option + " = " + requested + " is a " + t.type + ", not a " + type;
        } else if (const std::string why = Undecodable(t.name); !why.empty()) {
          problem = option + " = " + requested + " is " + why;
        }
      }
    }
    if (!requested.empty() && chosen.empty()) {
      problem = option + " = " + requested + ": no such topic (topics: " + TopicList(summary_.topics) + ")";
    } else if (requested.empty() && candidates.size() == 1) {
      chosen = candidates.front();
    } else if (requested.empty() && candidates.size() > 1) {
      problem = "several " + type + " topics (";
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
    o.max_points = uint64_t(options_.max_points_per_scan);
    return o;
  }

  // A codec's parse, with the place added to a BadMessage.
  template <class Parser>
  auto Parsed(const RawBagMessage& m, const Parser& parse) -> decltype(parse(m)) {
    try {
      return parse(m);
    } catch (const BadMessage& e) {
      throw Error(Where(m, topic_state_[*m.topic].count + 1, 0) + ": " + e.what());
    }
  }

  void InspectFirstScan() {
    backend_->Start({summary_.lidar_topic});
    RawBagMessage m;
    if (!backend_->Next(&m)) return;
    try {
      const RawPointCloud2 raw = Parsed(m, codec_.point_cloud2);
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
        summary_.warnings.push_back("NO PER-POINT TIME in " + summary_.lidar_topic + " (" + r.time.description +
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
    RawBagMessage m;
    int64_t first_ns = 0, last_stamp_ns = 0;
    try {
      while (backend_->Next(&m)) {
        if (accel.empty()) first_ns = m.receive_ns;
        if (m.receive_ns - first_ns > kImuProbeNs) break;
        const ImuSample imu = Parsed(m, codec_.imu);
        if (accel.empty()) first_imu_stamp_ns_ = imu.stamp_ns;
        last_stamp_ns = imu.stamp_ns;
        accel.push_back(imu.accel_m_s2);
        gyro.push_back(imu.gyro_rad_s);
      }
      const AccelUnitResult r =
          DetectAccelUnit(accel, gyro, options_.imu_accel_unit, summary_.path + ": " + summary_.imu_topic);
      accel_to_ms2_ = AccelUnitToMs2(r.unit);
      summary_.imu_accel_unit = AccelUnitName(r.unit);
      summary_.imu_gravity_norm = r.gravity_norm;
      CheckImuRate(accel.size(), last_stamp_ns);
    } catch (const std::exception& e) {
      const std::string what = dynamic_cast<const Error*>(&e)
                                   ? e.what()
                                   : summary_.path + ": " + summary_.imu_topic + ": " + e.what();
      summary_.warnings.push_back(what);
      if (problem_.empty()) problem_ = what;
    }
  }

  // The rate over the probe's header stamps; a slow IMU fails here, with the
  // rate, rather than later as an odometry that cannot keep up.
  void CheckImuRate(size_t samples, int64_t last_stamp_ns) const {
    if (options_.min_imu_rate_hz <= 0 || samples < 3 || !first_imu_stamp_ns_) return;
    const double span_s = (last_stamp_ns - *first_imu_stamp_ns_) * 1e-9;
    if (span_s <= 0) return;  // stamps going backwards are CheckOrder's to report
    const double rate_hz = double(samples - 1) / span_s;
    if (rate_hz >= options_.min_imu_rate_hz) return;
    char buf[200];
    std::snprintf(buf, sizeof(buf), ": IMU at %.1f Hz, slower than input.min_imu_rate_hz = %g", rate_hz,
                  options_.min_imu_rate_hz);
    throw Error(summary_.path + ": " + summary_.imu_topic + buf +
                " (the odometry integrates it between scans); set input.imu_topic=none to run LiDAR-only");
  }

  // A LiDAR stamping with its own clock (time since boot, or PTP without a
  // grandmaster) puts its scans far from the IMU samples; odometry then finds
  // no IMU for any scan. Seconds apart is already wrong; say so up front.
  void CheckClocks() {
    if (!first_scan_stamp_ns_ || !first_imu_stamp_ns_) return;
    const double apart_s =
        (*first_scan_stamp_ns_ + std::llround(options_.lidar_time_offset_s * 1e9) - *first_imu_stamp_ns_) * 1e-9;
    if (std::abs(apart_s) <= 1.0) return;
    char buf[96];
    std::snprintf(buf, sizeof(buf), "%.3f s", apart_s);
    summary_.warnings.push_back("the first scan's header stamp is " + std::string(buf) +
                                " from the first IMU sample's: the LiDAR and IMU clocks differ; set "
                                "input.lidar_time_offset_s");
  }

  std::string Where(const RawBagMessage& m, uint64_t index, int64_t stamp_ns) const {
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

  // A message with the header stamp of the one before it on its topic is a
  // copy (a recorder or a bag merge that stored it twice): dropped, counted.
  bool IsDuplicate(const RawBagMessage& m, int64_t stamp_ns) {
    const auto it = topic_state_.find(*m.topic);
    if (it == topic_state_.end() || it->second.count == 0 || it->second.last_stamp_ns != stamp_ns) return false;
    ++stats_.duplicate_messages;
    return true;
  }

  // Checks the order of header stamps on one topic; returns the message index.
  uint64_t CheckOrder(const RawBagMessage& m, int64_t stamp_ns, bool is_imu) {
    TopicState& t = topic_state_[*m.topic];
    const uint64_t index = ++t.count;
    if (index > 1 && stamp_ns < t.last_stamp_ns) {
      throw Error(Where(m, index, stamp_ns) + ": header stamp goes backwards by " +
                  std::to_string((t.last_stamp_ns - stamp_ns) * 1e-9) + " s");
    }
    if (is_imu && index > 1 && (stamp_ns - t.last_stamp_ns) * 1e-9 > options_.max_imu_gap_s) {
      throw Error(Where(m, index, stamp_ns) + ": IMU gap of " + std::to_string((stamp_ns - t.last_stamp_ns) * 1e-9) +
                  " s exceeds input.max_imu_gap_s = " + std::to_string(options_.max_imu_gap_s));
    }
    t.last_stamp_ns = stamp_ns;
    return index;
  }

  // Decodes and checks one message into pending_; false at the end of the bag.
  bool Pull() {
    RawBagMessage m;
    if (!backend_->Next(&m)) return false;
    LogMessage out;
    if (*m.topic == summary_.lidar_topic) {
      if (!PullScan(m, &out)) return true;
    } else if (*m.topic == summary_.imu_topic) {
      out.kind = LogMessage::Kind::kImu;
      out.imu = Parsed(m, codec_.imu);
      out.stamp_ns = out.imu.stamp_ns;
      if (IsDuplicate(m, out.stamp_ns)) return true;
      CheckOrder(m, out.stamp_ns, true);
      out.imu.accel_m_s2 *= accel_to_ms2_;
    } else {
      out.kind = LogMessage::Kind::kGnss;
      out.gnss = Parsed(m, codec_.nav_sat_fix);
      out.stamp_ns = out.gnss.stamp_ns;
      if (IsDuplicate(m, out.stamp_ns)) return true;
      CheckOrder(m, out.stamp_ns, false);
    }
    newest_ns_ = std::max(newest_ns_, out.stamp_ns);
    pending_.emplace(std::make_pair(out.stamp_ns, sequence_++), std::move(out));
    return true;
  }

  // False when the scan is skipped (empty and skip_empty_scans).
  bool PullScan(const RawBagMessage& m, LogMessage* out) {
    const RawPointCloud2 raw = Parsed(m, codec_.point_cloud2);
    if (IsDuplicate(m, raw.stamp_ns)) return false;
    const uint64_t index = CheckOrder(m, raw.stamp_ns, false);
    const std::string where = Where(m, index, raw.stamp_ns);
    PointCloud2DecodeResult r = DecodePointCloud2(raw, DecodeOptions(), where);
    if (!time_layout_ && r.time.present) time_layout_ = r.time;
    stats_.dropped_invalid_points += r.scan.dropped_invalid;
    stats_.dropped_near_points += r.dropped_near;
    if (r.scan.cloud.empty()) {
      if (!options_.skip_empty_scans) {
        throw Error(where + ": scan has no valid points (" + std::to_string(raw.width * raw.height) + " points, " +
                    std::to_string(r.scan.dropped_invalid) + " NaN/inf, " + std::to_string(r.dropped_near) +
                    " closer than input.min_range_m); set input.skip_empty_scans to skip such scans");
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
  std::unique_ptr<BagBackend> backend_;
  BagCodec codec_;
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

std::unique_ptr<SurveyReader> MakeMessageLogReader(const config::InputOptions& options,
                                                   std::unique_ptr<BagBackend> backend, BagCodec codec,
                                                   LogSummary seed, const std::string& truncation) {
  return std::make_unique<MessageLogReader>(options, std::move(backend), std::move(codec), std::move(seed),
                                            truncation);
}

}  // namespace forestinv::io
