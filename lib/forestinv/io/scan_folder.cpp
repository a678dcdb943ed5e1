#include "forestinv/io/scan_folder.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <optional>

#include "forestinv/core/error.hpp"
#include "forestinv/io/imu_csv.hpp"
#include "forestinv/io/imu_units.hpp"
#include "forestinv/io/pcd.hpp"
#include "forestinv/io/ply.hpp"
#include "forestinv/io/point_time_rule.hpp"
#include "forestinv/io/scan_stamps.hpp"

namespace forestinv::io {
namespace {

namespace fs = std::filesystem;

enum class ScanKind { kKittiBin, kPcd, kPly };

// The first seconds of IMU data decide the acceleration unit, as for bags.
constexpr int64_t kImuProbeNs = 2'000'000'000;

bool KindOf(const fs::path& p, ScanKind* kind) {
  std::string ext = p.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return char(std::tolower(c)); });
  if (ext == ".bin") *kind = ScanKind::kKittiBin;
  else if (ext == ".pcd") *kind = ScanKind::kPcd;
  else if (ext == ".ply") *kind = ScanKind::kPly;
  else return false;
  return true;
}

const char* KindName(ScanKind kind) {
  return kind == ScanKind::kKittiBin ? "KITTI .bin" : kind == ScanKind::kPcd ? ".pcd" : ".ply";
}

std::vector<fs::path> ScanFilesIn(const fs::path& dir) {
  std::vector<fs::path> files;
  std::error_code ec;
  ScanKind kind;
  for (const auto& entry : fs::directory_iterator(dir, ec)) {
    if (entry.is_regular_file(ec) && KindOf(entry.path(), &kind)) files.push_back(entry.path());
  }
  std::sort(files.begin(), files.end(), [](const fs::path& a, const fs::path& b) {
    return a.filename().string() < b.filename().string();
  });
  return files;
}

// The folder with the scans: the path itself, or its velodyne/ as KITTI lays it out.
fs::path ScanDirOf(const fs::path& root) {
  std::error_code ec;
  if (!fs::is_directory(root, ec)) return {};
  if (!ScanFilesIn(root).empty()) return root;
  if (!ScanFilesIn(root / "velodyne").empty()) return root / "velodyne";
  return {};
}

PointCloud ReadKittiBin(const fs::path& path) {
  std::error_code ec;
  const uintmax_t size = fs::file_size(path, ec);
  if (ec) throw Error(path.string() + ": cannot read");
  if (size % 16 != 0) {
    throw Error(path.string() + ": size " + std::to_string(size) +
                " is not a multiple of 16 bytes (KITTI float32 x, y, z, intensity)");
  }
  std::vector<float> raw(size / 4);
  std::ifstream in(path, std::ios::binary);
  in.read(reinterpret_cast<char*>(raw.data()), std::streamsize(size));
  if (!in) throw Error(path.string() + ": read error");
  PointCloud cloud;
  const size_t n = raw.size() / 4;
  cloud.xyz.resize(n);
  auto& intensity = cloud.AddField(fields::kIntensity, FieldType::kFloat32);
  for (size_t i = 0; i < n; ++i) {
    cloud.xyz[i] = Eigen::Vector3d(raw[4 * i], raw[4 * i + 1], raw[4 * i + 2]);
    intensity[i] = raw[4 * i + 3];
  }
  return cloud;
}

class ScanFolderReader : public SurveyReader {
 public:
  ScanFolderReader(const std::string& path, const config::InputOptions& options)
      : options_(options), lidar_offset_ns_(std::llround(options.lidar_time_offset_s * 1e9)) {
    const fs::path root(path);
    if (!fs::exists(root)) throw Error(path + ": no such file");
    const fs::path scan_dir = ScanDirOf(root);
    if (scan_dir.empty()) throw Error(path + ": not a scan folder (no .bin, .pcd or .ply files)");
    const std::vector<fs::path> files = ScanFilesIn(scan_dir);
    KindOf(files[0], &kind_);
    for (const fs::path& f : files) {
      ScanKind k;
      KindOf(f, &k);
      if (k != kind_) {
        throw Error(path + ": mixed scan kinds (" + files[0].filename().string() + " and " +
                    f.filename().string() + "); keep one kind per folder");
      }
      scans_.push_back({f, 0, ""});
    }
    AssignStamps(root, scan_dir, scans_);

    summary_.path = path;
    summary_.format = std::string("scan folder (") + KindName(kind_) + ")";
    summary_.compression = "none";
    std::error_code ec;
    for (const ScanEntry& s : scans_) summary_.size_bytes += fs::file_size(s.file, ec);
    summary_.lidar_topic = "scans";
    summary_.topics.push_back({"scans", std::string(KindName(kind_)) + " scan files", scans_.size(),
                               scans_.front().stamp_ns, scans_.back().stamp_ns});
    summary_.start_ns = scans_.front().stamp_ns;
    summary_.end_ns = scans_.back().stamp_ns;
    InspectFirstScan();
    if (options_.imu_topic != "none" && fs::is_regular_file(root / "imu.csv")) {
      imu_path_ = root / "imu.csv";
      summary_.size_bytes += fs::file_size(imu_path_, ec);
      InspectImu();
      imu_ = std::make_unique<ImuCsv>(imu_path_);
    } else if (options_.imu_topic != "none") {
      summary_.warnings.push_back("no imu.csv in " + path + ": LiDAR-only");
    }
  }

  const LogSummary& Summary() const override { return summary_; }
  const ReadStats& Stats() const override { return stats_; }

  bool Next(LogMessage* message) override {
    if (imu_ && !imu_problem_.empty()) throw Error(imu_problem_);
    while (true) {
      if (imu_ && !pending_imu_) PullImu();
      const bool have_scan = next_scan_ < scans_.size();
      if (!have_scan && !pending_imu_) return false;
      const int64_t scan_ns = have_scan ? scans_[next_scan_].stamp_ns + lidar_offset_ns_ : 0;
      if (pending_imu_ && (!have_scan || pending_imu_->stamp_ns <= scan_ns)) {
        message->kind = LogMessage::Kind::kImu;
        message->stamp_ns = pending_imu_->stamp_ns;
        message->imu = *pending_imu_;
        pending_imu_.reset();
        ++stats_.imu_samples;
        return true;
      }
      const size_t index = next_scan_++;
      if (index > 0 && scans_[index].stamp_ns < scans_[index - 1].stamp_ns) {
        throw Error(scans_[index].origin + ": scan " + scans_[index].file.filename().string() + " at " +
                    Seconds(scans_[index].stamp_ns) + " s is before the previous scan at " +
                    Seconds(scans_[index - 1].stamp_ns) + " s (timestamps going backwards)");
      }
      Scan scan;
      if (!LoadScan(scans_[index], &scan)) continue;
      scan.stamp_ns += lidar_offset_ns_;
      message->kind = LogMessage::Kind::kScan;
      message->stamp_ns = scan.stamp_ns;
      message->scan = std::move(scan);
      ++stats_.scans;
      return true;
    }
  }

 private:
  static std::string Seconds(int64_t ns) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.9f", ns * 1e-9);
    return buf;
  }

  PointCloud ReadCloud(const fs::path& file) const {
    if (kind_ == ScanKind::kKittiBin) return ReadKittiBin(file);
    return kind_ == ScanKind::kPcd ? ReadPcd(file.string()) : ReadPly(file.string());
  }

  // False when the scan had no valid point and is skipped (input.skip_empty_scans).
  bool LoadScan(const ScanEntry& entry, Scan* scan) {
    const std::string file = entry.file.string();
    scan->stamp_ns = entry.stamp_ns;
    scan->frame_id = "lidar";
    scan->cloud = ReadCloud(entry.file);
    if (!time_rule_) time_rule_ = ChoosePointTime(scan->cloud, options_.point_time, entry.stamp_ns, file);
    if (!time_rule_->field.empty()) ApplyPointTime(*time_rule_, entry.stamp_ns, file, &scan->cloud);
    scan->has_point_time = !time_rule_->field.empty();

    PointCloud& cloud = scan->cloud;
    std::vector<bool> keep(cloud.size(), true);
    size_t near = 0;
    for (size_t i = 0; i < cloud.size(); ++i) {
      if (!cloud.xyz[i].allFinite()) {
        keep[i] = false;
        ++scan->dropped_invalid;
      } else if (cloud.xyz[i].norm() < options_.min_range_m) {
        keep[i] = false;
        ++near;
      }
    }
    const size_t total = cloud.size();
    cloud.Filter(keep);
    stats_.dropped_invalid_points += scan->dropped_invalid;
    stats_.dropped_near_points += near;
    if (!cloud.empty()) return true;
    if (!options_.skip_empty_scans) {
      throw Error(file + ": scan has no valid points (" + std::to_string(total) + " points, " +
                  std::to_string(scan->dropped_invalid) + " NaN/inf, " + std::to_string(near) +
                  " closer than input.min_range_m); set input.skip_empty_scans to skip such scans");
    }
    ++stats_.skipped_empty_scans;
    return false;
  }

  void InspectFirstScan() {
    try {
      const PointCloud cloud = ReadCloud(scans_[0].file);
      const char* xyz_type = kind_ == ScanKind::kKittiBin ? "float32" : "coordinate";
      for (const char* axis : {"x", "y", "z"}) summary_.point_fields.push_back({axis, xyz_type});
      for (const PointField& f : cloud.fields()) summary_.point_fields.push_back({f.name, FieldTypeName(f.type)});
      const PointTimeRule rule =
          ChoosePointTime(cloud, options_.point_time, scans_[0].stamp_ns, scans_[0].file.string());
      summary_.point_time_convention = rule.description;
      if (rule.field.empty() && options_.point_time != "none") {
        summary_.warnings.push_back("NO PER-POINT TIME in the scans (" + rule.description +
                                    "): scans cannot be deskewed, so motion during each sweep will smear the map");
      }
    } catch (const Error& e) {
      summary_.warnings.push_back(e.what());  // Next() meets the same scan and throws
    }
  }

  void InspectImu() {
    ImuCsv csv(imu_path_);
    std::vector<Eigen::Vector3d> accel, gyro;
    ImuSample s;
    TopicSummary topic{"imu", "IMU CSV (stamp, gyro rad/s, accel)", 0, 0, 0};
    while (csv.Read(&s)) {
      if (topic.message_count++ == 0) topic.first_stamp_ns = s.stamp_ns;
      topic.last_stamp_ns = s.stamp_ns;
      if (s.stamp_ns - topic.first_stamp_ns <= kImuProbeNs) {
        accel.push_back(s.accel_m_s2);
        gyro.push_back(s.gyro_rad_s);
      }
    }
    summary_.topics.push_back(topic);
    summary_.imu_topic = topic.name;
    if (topic.message_count > 0) {
      summary_.start_ns = std::min(summary_.start_ns, topic.first_stamp_ns);
      summary_.end_ns = std::max(summary_.end_ns, topic.last_stamp_ns);
    }
    try {
      const AccelUnitResult r = DetectAccelUnit(accel, gyro, options_.imu_accel_unit, imu_path_.string());
      accel_to_ms2_ = AccelUnitToMs2(r.unit);
      summary_.imu_accel_unit = AccelUnitName(r.unit);
      summary_.imu_gravity_norm = r.gravity_norm;
    } catch (const Error& e) {
      summary_.warnings.push_back(e.what());
      imu_problem_ = e.what();
    }
  }

  void PullImu() {
    ImuSample s;
    if (!imu_->Read(&s)) {
      imu_.reset();
      return;
    }
    if (have_imu_ && s.stamp_ns < last_imu_ns_) {
      throw Error(imu_->Where() + ": IMU stamp goes backwards by " + Seconds(last_imu_ns_ - s.stamp_ns) + " s");
    }
    if (have_imu_ && (s.stamp_ns - last_imu_ns_) * 1e-9 > options_.max_imu_gap_s) {
      throw Error(imu_->Where() + ": IMU gap of " + Seconds(s.stamp_ns - last_imu_ns_) +
                  " s exceeds input.max_imu_gap_s = " + std::to_string(options_.max_imu_gap_s));
    }
    have_imu_ = true;
    last_imu_ns_ = s.stamp_ns;
    s.accel_m_s2 *= accel_to_ms2_;
    pending_imu_ = s;
  }

  config::InputOptions options_;
  int64_t lidar_offset_ns_ = 0;
  ScanKind kind_ = ScanKind::kKittiBin;
  std::vector<ScanEntry> scans_;
  size_t next_scan_ = 0;
  std::optional<PointTimeRule> time_rule_;
  fs::path imu_path_;
  std::unique_ptr<ImuCsv> imu_;
  std::optional<ImuSample> pending_imu_;
  bool have_imu_ = false;
  int64_t last_imu_ns_ = 0;
  double accel_to_ms2_ = 1.0;
  std::string imu_problem_;
  LogSummary summary_;
  ReadStats stats_;
};

}  // namespace

bool IsScanFolder(const std::string& path) { return !ScanDirOf(fs::path(path)).empty(); }

std::unique_ptr<SurveyReader> OpenScanFolder(const std::string& path, const config::InputOptions& options) {
  return std::make_unique<ScanFolderReader>(path, options);
}

}  // namespace forestinv::io
