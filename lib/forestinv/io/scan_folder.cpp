#include "forestinv/io/scan_folder.hpp"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <optional>
#include <sstream>

#include "forestinv/core/error.hpp"
#include "forestinv/io/imu_units.hpp"
#include "forestinv/io/pcd.hpp"
#include "forestinv/io/ply.hpp"

namespace forestinv::io {
namespace {

namespace fs = std::filesystem;

enum class ScanKind { kKittiBin, kPcd, kPly };

// The first seconds of IMU data decide the acceleration unit, as for bags.
constexpr int64_t kImuProbeNs = 2'000'000'000;
// Absolute per-point times further than this from the scan stamp are on
// another clock than the stamps file: offsets then count from the sweep's first point.
constexpr int64_t kMaxAbsoluteSkewNs = 1'000'000'000;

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

bool AllDigits(const std::string& s) {
  return std::all_of(s.begin(), s.end(), [](unsigned char c) { return std::isdigit(c); });
}

// Seconds as text to nanoseconds. Plain decimals are converted digit by
// digit, since a double holds 1.7e9 s only to ~0.2 µs; scientific notation
// (KITTI's "1.037359e-01") goes through strtod.
bool ParseSecondsNs(const std::string& s, int64_t* ns) {
  if (s.empty()) return false;
  if (s.find_first_of("eE") != std::string::npos) {
    char* end = nullptr;
    const double v = std::strtod(s.c_str(), &end);
    if (end != s.c_str() + s.size() || !std::isfinite(v) || std::abs(v) > 9e9) return false;
    *ns = std::llround(v * 1e9);
    return true;
  }
  const bool negative = s[0] == '-';
  const size_t start = negative || s[0] == '+' ? 1 : 0;
  const size_t dot = s.find('.', start);
  const std::string whole = s.substr(start, dot == std::string::npos ? std::string::npos : dot - start);
  const std::string frac = dot == std::string::npos ? "" : s.substr(dot + 1);
  if ((whole.empty() && frac.empty()) || !AllDigits(whole) || !AllDigits(frac) || whole.size() > 10) return false;
  int64_t v = (whole.empty() ? 0 : std::stoll(whole)) * 1'000'000'000;
  if (!frac.empty()) {
    v += std::stoll((frac + "000000000").substr(0, 9));
    if (frac.size() > 9 && frac[9] >= '5') ++v;  // round to the nearest nanosecond
  }
  *ns = negative ? -v : v;
  return true;
}

// A stamp: seconds, or nanoseconds when it is an integer above 1e12 (no
// survey lasts 1e12 s, and no epoch stamp in seconds is that large).
bool ParseStampNs(const std::string& s, int64_t* ns) {
  if (AllDigits(s) && s.size() >= 13 && s.size() <= 19) {
    *ns = std::stoll(s);
    return true;
  }
  return ParseSecondsNs(s, ns);
}

struct ScanEntry {
  fs::path file;
  int64_t stamp_ns = 0;  // sensor clock, before input.lidar_time_offset_s
  std::string origin;    // where the stamp came from, for errors: "times.txt line 4"
};

// Fills the stamps from times.txt/timestamps.txt, or from the scan names.
void AssignStamps(const fs::path& root, const fs::path& scan_dir, std::vector<ScanEntry>& scans) {
  fs::path stamps_file;
  for (const fs::path& dir : {root, scan_dir}) {
    for (const char* name : {"times.txt", "timestamps.txt"}) {
      if (stamps_file.empty() && fs::is_regular_file(dir / name)) stamps_file = dir / name;
    }
  }
  if (stamps_file.empty()) {
    for (ScanEntry& s : scans) {
      const std::string stem = s.file.stem().string();
      const bool looks_like_stamp = stem.find('.') != std::string::npos || (AllDigits(stem) && stem.size() >= 16);
      if (!looks_like_stamp || !ParseStampNs(stem, &s.stamp_ns)) {
        throw Error(root.string() + ": no times.txt or timestamps.txt, and the scan names are not stamps (" +
                    s.file.filename().string() + ")");
      }
      s.origin = s.file.string();
    }
    return;
  }
  const std::string where = stamps_file.string();
  std::ifstream in(stamps_file);
  struct Row {
    std::string name;
    int64_t stamp_ns;
    int line;
  };
  std::vector<Row> rows;
  size_t columns = 0;
  std::string line;
  for (int number = 1; std::getline(in, line); ++number) {
    std::istringstream words(line);
    std::vector<std::string> tokens;
    for (std::string w; words >> w;) tokens.push_back(w);
    if (tokens.empty() || tokens[0][0] == '#') continue;
    if (columns == 0) columns = tokens.size();
    if (tokens.size() != columns || columns > 2) {
      throw Error(where + " line " + std::to_string(number) +
                  ": expected one stamp, or a scan name and a stamp, per line (as on the first line)");
    }
    Row row{columns == 2 ? tokens[0] : "", 0, number};
    if (!ParseStampNs(tokens.back(), &row.stamp_ns)) {
      throw Error(where + " line " + std::to_string(number) + ": cannot read stamp '" + tokens.back() + "'");
    }
    rows.push_back(row);
  }
  if (columns <= 1) {
    if (rows.size() != scans.size()) {
      throw Error(where + ": " + std::to_string(rows.size()) + " stamps for " + std::to_string(scans.size()) +
                  " scans");
    }
    for (size_t i = 0; i < scans.size(); ++i) {
      scans[i].stamp_ns = rows[i].stamp_ns;
      scans[i].origin = where + " line " + std::to_string(rows[i].line);
    }
    return;
  }
  std::vector<bool> used(rows.size(), false);
  for (ScanEntry& s : scans) {
    const auto it = std::find_if(rows.begin(), rows.end(), [&](const Row& r) {
      return r.name == s.file.filename().string() || r.name == s.file.stem().string();
    });
    if (it == rows.end()) throw Error(where + ": no stamp for scan " + s.file.filename().string());
    used[size_t(it - rows.begin())] = true;
    s.stamp_ns = it->stamp_ns;
    s.origin = where + " line " + std::to_string(it->line);
  }
  for (size_t r = 0; r < rows.size(); ++r) {
    if (!used[r]) {
      throw Error(where + " line " + std::to_string(rows[r].line) + ": no scan named '" + rows[r].name +
                  "' in " + scan_dir.string());
    }
  }
}

bool ParseDouble(const std::string& s, double* v) {
  const char* end = s.data() + s.size();
  const auto r = std::from_chars(s.data(), end, *v);
  return r.ec == std::errc() && r.ptr == end;
}

std::string Trim(const std::string& s) {
  const size_t a = s.find_first_not_of(" \t\r");
  const size_t b = s.find_last_not_of(" \t\r");
  return a == std::string::npos ? "" : s.substr(a, b - a + 1);
}

std::vector<std::string> SplitCsv(const std::string& line) {
  std::vector<std::string> cells;
  std::stringstream ss(line);
  for (std::string cell; std::getline(ss, cell, ',');) cells.push_back(Trim(cell));
  return cells;
}

// imu.csv, one sample per line; accelerations as written (unit decided by the caller).
class ImuCsv {
 public:
  explicit ImuCsv(const fs::path& path) : path_(path.string()), in_(path) {
    std::string header;
    if (!in_ || !std::getline(in_, header)) throw Error(path_ + ": cannot read the header line");
    line_ = 1;
    const std::vector<std::string> names = SplitCsv(header);
    columns_ = names.size();
    auto find = [&](const char* name) {
      const auto it = std::find(names.begin(), names.end(), name);
      return it == names.end() ? -1 : int(it - names.begin());
    };
    stamp_in_seconds_ = find("stamp_ns") < 0 && find("stamp_s") >= 0;
    index_[0] = stamp_in_seconds_ ? find("stamp_s") : find("stamp_ns");
    const char* kRequired[] = {"gx", "gy", "gz", "ax", "ay", "az"};
    for (int k = 0; k < 6; ++k) index_[1 + k] = find(kRequired[k]);
    for (int k = 0; k < 7; ++k) {
      if (index_[k] < 0) {
        throw Error(path_ + " line 1: missing column '" + (k == 0 ? "stamp_ns" : kRequired[k - 1]) +
                    "' (expected stamp_ns or stamp_s, gx, gy, gz, ax, ay, az)");
      }
    }
    const char* kQuaternion[] = {"qx", "qy", "qz", "qw"};
    for (int k = 0; k < 4; ++k) quaternion_[k] = find(kQuaternion[k]);
    has_orientation_ = std::all_of(std::begin(quaternion_), std::end(quaternion_), [](int i) { return i >= 0; });
  }

  bool Read(ImuSample* s) {
    std::string line;
    while (std::getline(in_, line)) {
      ++line_;
      if (Trim(line).empty()) continue;
      const std::vector<std::string> cells = SplitCsv(line);
      if (cells.size() != columns_) {
        throw Error(Where() + ": expected " + std::to_string(columns_) + " values, found " +
                    std::to_string(cells.size()));
      }
      const std::string& stamp = cells[size_t(index_[0])];
      const bool stamp_ok = stamp_in_seconds_ ? ParseSecondsNs(stamp, &s->stamp_ns)
                                              : std::from_chars(stamp.data(), stamp.data() + stamp.size(),
                                                                s->stamp_ns).ptr == stamp.data() + stamp.size();
      if (!stamp_ok || stamp.empty()) throw Error(Where() + ": cannot read stamp '" + stamp + "'");
      double v[6];
      for (int k = 0; k < 6; ++k) {
        if (!ParseDouble(cells[size_t(index_[1 + k])], &v[k])) {
          throw Error(Where() + ": cannot read value '" + cells[size_t(index_[1 + k])] + "'");
        }
      }
      s->gyro_rad_s = Eigen::Vector3d(v[0], v[1], v[2]);
      s->accel_m_s2 = Eigen::Vector3d(v[3], v[4], v[5]);
      s->has_orientation = has_orientation_;
      for (int k = 0; k < 4 && has_orientation_; ++k) {
        if (!ParseDouble(cells[size_t(quaternion_[k])], &s->orientation_xyzw[k])) {
          throw Error(Where() + ": cannot read quaternion value '" + cells[size_t(quaternion_[k])] + "'");
        }
      }
      return true;
    }
    return false;
  }

  std::string Where() const { return path_ + " line " + std::to_string(line_); }

 private:
  std::string path_;
  std::ifstream in_;
  int line_ = 0;
  size_t columns_ = 0;
  bool stamp_in_seconds_ = false;
  int index_[7] = {};
  int quaternion_[4] = {};
  bool has_orientation_ = false;
};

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

// How per-point time is read from the scans: decided on the first scan, kept for all.
struct PointTimeRule {
  std::string field;        // source field; empty when there is no per-point time
  double ns_per_unit = 1;   // 1e9 for seconds
  bool absolute = false;    // values on a clock rather than offsets from the stamp
  bool from_first_point = false;  // absolute, but on another clock than the stamps file
  std::string description;
};

PointTimeRule ChoosePointTime(const PointCloud& cloud, const std::string& option, int64_t stamp_ns,
                              const std::string& file) {
  PointTimeRule rule;
  if (option == "none") {
    rule.description = "none (input.point_time = none)";
    return rule;
  }
  struct Candidate {
    const char* convention;
    const char* field;
    double ns_per_unit;  // 0: absolute, unit by magnitude
    bool absolute;
  };
  static const Candidate kCandidates[] = {
      {"auto", fields::kTimeOffsetNs, 1, false}, {"velodyne", "time", 1e9, false},
      {"ouster", "t", 1, false},                 {"hesai", "timestamp", 1e9, true},
      {"livox", "timestamp", 1, true},           {"auto", "timestamp", 0, true}};
  for (const Candidate& c : kCandidates) {
    const bool applies = option == "auto" ? std::strcmp(c.field, "timestamp") != 0 || c.ns_per_unit == 0
                                          : option == c.convention;
    if (!applies) continue;
    const PointField* f = cloud.FindField(c.field);
    if (f == nullptr) {
      if (option == "auto") continue;
      std::string names;
      for (const PointField& g : cloud.fields()) names += (names.empty() ? "" : ", ") + g.name;
      throw Error(file + ": input.point_time = " + option + " needs field '" + c.field +
                  "', which the scan lacks (fields: " + (names.empty() ? "none" : names) + ")");
    }
    rule.field = c.field;
    rule.absolute = c.absolute;
    rule.ns_per_unit = c.ns_per_unit;
    double lo = f->values.empty() ? 0 : *std::min_element(f->values.begin(), f->values.end());
    if (c.ns_per_unit == 0) rule.ns_per_unit = std::abs(lo) > 1e12 ? 1 : 1e9;
    const std::string unit = rule.ns_per_unit == 1 ? "nanoseconds" : "seconds";
    rule.description = "field " + rule.field + " " + FieldTypeName(f->type) + ", " + unit +
                       (rule.absolute ? " (absolute)" : " relative to the scan stamp");
    if (rule.absolute && std::abs(lo * rule.ns_per_unit - double(stamp_ns)) > kMaxAbsoluteSkewNs) {
      rule.from_first_point = true;
      rule.description += ", on another clock than the stamps: offsets from each sweep's first point";
    }
    return rule;
  }
  rule.description = "none (no time_offset_ns, time, t or timestamp field)";
  return rule;
}

void ApplyPointTime(const PointTimeRule& rule, int64_t stamp_ns, const std::string& file, PointCloud* cloud) {
  const PointField* f = cloud->FindField(rule.field);
  if (f == nullptr) throw Error(file + ": no field '" + rule.field + "', which the first scan had");
  std::vector<double> offsets = f->values;
  double origin = 0;
  if (rule.absolute) {
    origin = rule.from_first_point && !offsets.empty() ? *std::min_element(offsets.begin(), offsets.end()) * rule.ns_per_unit
                                                       : double(stamp_ns);
  }
  for (double& v : offsets) v = v * rule.ns_per_unit - origin;
  if (rule.field != fields::kTimeOffsetNs) cloud->RemoveField(rule.field);
  cloud->AddField(fields::kTimeOffsetNs, FieldType::kFloat64) = std::move(offsets);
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
