#include "forestinv/pipeline/labelled_scans.hpp"

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "forestinv/core/error.hpp"
#include "forestinv/core/semantic_class.hpp"
#include "forestinv/io/cloud_file.hpp"
#include "forestinv/io/survey_reader.hpp"
#include "forestinv/segment/map_labels.hpp"

namespace forestinv::pipeline {
namespace fs = std::filesystem;
namespace {

constexpr const char* kTruthLabels = "truth_labels.bag";

uint8_t ClassOf(SemanticClass c) { return static_cast<uint8_t>(c); }

// The survey log of a simulated folder: survey.bag, or the ROS 2 folder survey/.
std::string SimulatedLog(const fs::path& dir) {
  for (const char* name : {"survey.bag", "survey"}) {
    if (fs::exists(dir / name)) return (dir / name).string();
  }
  throw Error(dir.string() + ": simulated survey folder without survey.bag or survey/");
}

config::InputOptions ScanInput(const config::InputOptions& input) {
  config::InputOptions o = input;
  o.imu_topic = "none";  // training needs the scans only
  o.gnss_topic = "none";
  return o;
}

bool NextScan(io::SurveyReader& reader, io::LogMessage* m) {
  while (reader.Next(m)) {
    if (m->kind == io::LogMessage::Kind::kScan) return true;
  }
  return false;
}

void ReadSimulated(const fs::path& dir, const config::InputOptions& input, int stride,
                   const std::function<void(const LabelledScan&)>& on_scan) {
  const std::string log = SimulatedLog(dir);
  const std::string labels_path = (dir / kTruthLabels).string();
  auto scans = io::OpenSurvey(log, ScanInput(input));
  auto labels = io::OpenSurvey(labels_path, ScanLabelLogInput(input));
  io::LogMessage s, l;
  size_t index = 0;
  while (NextScan(*scans, &s)) {
    if (!NextScan(*labels, &l)) {
      throw Error(labels_path + ": ends before " + log + " (no labels for scan " + std::to_string(index) + ")");
    }
    const size_t this_index = index++;
    if (this_index % static_cast<size_t>(stride) != 0) continue;
    if (s.scan.stamp_ns != l.scan.stamp_ns || s.scan.cloud.size() != l.scan.cloud.size()) {
      throw Error(labels_path + ": labels of scan " + std::to_string(this_index) + " do not match " + log +
                  " (stamp or point count differs)");
    }
    const PointField* field = l.scan.cloud.FindField(fields::kLabel);
    if (!field) throw Error(labels_path + ": scans have no \"label\" field");
    LabelledScan out;
    out.stamp_ns = s.scan.stamp_ns;
    out.scan = std::move(s.scan.cloud);
    out.label.resize(field->values.size());
    for (size_t i = 0; i < field->values.size(); ++i) {
      const double v = field->values[i];
      if (!(v >= 0 && v < kNumSemanticClasses)) {
        throw Error(labels_path + ": scan " + std::to_string(this_index) + " has label " + std::to_string(v) +
                    " outside 0..4");
      }
      out.label[i] = static_cast<uint8_t>(v);
    }
    on_scan(out);
  }
}

std::vector<fs::path> KittiScans(const fs::path& dir) {
  std::vector<fs::path> bins;
  for (const auto& e : fs::directory_iterator(dir / "velodyne")) {
    if (e.path().extension() == ".bin") bins.push_back(e.path());
  }
  std::sort(bins.begin(), bins.end());
  if (bins.empty()) throw Error((dir / "velodyne").string() + ": no .bin scans");
  return bins;
}

// The point-cloud files of a folder of labelled scans, by name.
std::vector<fs::path> CloudScans(const fs::path& dir) {
  std::vector<fs::path> files;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir, ec)) {
    if (e.is_regular_file() && io::IsPointCloudFile(e.path().string())) files.push_back(e.path());
  }
  std::sort(files.begin(), files.end());
  return files;
}

// Each file one scan in the sensor's frame; its labels from a `label` field of
// SemanticClass values or a LAS classification (2 ground; 3, 4, 5 foliage;
// 64 trunk; 0, 1 unlabelled; other codes other).
void ReadClouds(const fs::path& dir, int stride, const std::function<void(const LabelledScan&)>& on_scan) {
  const std::vector<fs::path> files = CloudScans(dir);
  for (size_t k = 0; k < files.size(); k += static_cast<size_t>(stride)) {
    LabelledScan out;
    out.stamp_ns = static_cast<int64_t>(k);
    out.scan = io::ReadPointCloud(files[k].string());
    segment::LabelSource source = segment::LabelSource::kNone;
    if (out.scan.HasField("label")) {
      source = segment::LabelSource::kLabelField;
    } else if (out.scan.HasField("classification")) {
      source = segment::LabelSource::kClassification;
    } else {
      throw Error(files[k].string() + ": no labels (a `label` field or a LAS classification)");
    }
    try {
      out.label = segment::LabelsFromCloud(out.scan, source);
    } catch (const Error& e) {
      throw Error(files[k].string() + ": " + e.what());
    }
    out.scan.RemoveField("label");
    out.scan.RemoveField("classification");
    on_scan(out);
  }
}

template <class T>
std::vector<T> ReadRaw(const fs::path& path, size_t record) {
  std::error_code ec;
  const auto size = fs::file_size(path, ec);
  if (ec) throw Error(path.string() + ": cannot read: " + ec.message());
  if (size % (record * sizeof(T)) != 0) {
    throw Error(path.string() + ": size " + std::to_string(size) + " is not a whole number of records");
  }
  std::vector<T> data(size / sizeof(T));
  std::ifstream in(path, std::ios::binary);
  if (!in.read(reinterpret_cast<char*>(data.data()), static_cast<std::streamsize>(size))) {
    throw Error(path.string() + ": read failed");
  }
  return data;
}

void ReadKitti(const fs::path& dir, int stride, const std::map<uint32_t, uint8_t>& classes,
               const std::function<void(const LabelledScan&)>& on_scan) {
  const std::vector<fs::path> bins = KittiScans(dir);
  for (size_t k = 0; k < bins.size(); k += static_cast<size_t>(stride)) {
    const fs::path label_path = dir / "labels" / (bins[k].stem().string() + ".label");
    if (!fs::exists(label_path)) throw Error(label_path.string() + ": missing (scan " + bins[k].string() + ")");
    const std::vector<float> xyzi = ReadRaw<float>(bins[k], 4);
    const std::vector<uint32_t> raw = ReadRaw<uint32_t>(label_path, 1);
    if (raw.size() * 4 != xyzi.size()) {
      throw Error(label_path.string() + ": " + std::to_string(raw.size()) + " labels for " +
                  std::to_string(xyzi.size() / 4) + " points");
    }
    LabelledScan out;
    out.stamp_ns = static_cast<int64_t>(k);
    auto& intensity = out.scan.AddField(fields::kIntensity, FieldType::kFloat32);
    out.scan.xyz.reserve(raw.size());
    intensity.reserve(raw.size());
    out.label.reserve(raw.size());
    for (size_t i = 0; i < raw.size(); ++i) {
      out.scan.xyz.emplace_back(xyzi[4 * i], xyzi[4 * i + 1], xyzi[4 * i + 2]);
      intensity.push_back(xyzi[4 * i + 3]);
      // The lower 16 bits are the semantic class, the upper the instance.
      const auto it = classes.find(raw[i] & 0xFFFFu);
      out.label.push_back(it == classes.end() ? ClassOf(SemanticClass::kOther) : it->second);
    }
    on_scan(out);
  }
}

uint8_t ClassByName(const std::string& name, const std::string& entry) {
  for (int c = 0; c < kNumSemanticClasses; ++c) {
    if (name == SemanticClassName(static_cast<SemanticClass>(c))) return static_cast<uint8_t>(c);
  }
  throw Error("kitti class map: \"" + entry + "\": class must be unlabelled, ground, trunk, foliage or other");
}

}  // namespace

config::InputOptions ScanLabelLogInput(const config::InputOptions& input) {
  config::InputOptions o = input;
  o.lidar_topic = "";  // the label bag holds one PointCloud2 topic
  o.imu_topic = "none";
  o.gnss_topic = "none";
  o.point_time = "none";
  return o;
}

std::map<uint32_t, uint8_t> DefaultKittiClassMap() {
  std::map<uint32_t, uint8_t> m;
  for (uint32_t id : {0u, 1u}) m[id] = ClassOf(SemanticClass::kUnlabelled);
  for (uint32_t id : {40u, 44u, 48u, 49u, 72u}) m[id] = ClassOf(SemanticClass::kGround);
  for (uint32_t id : {71u, 80u}) m[id] = ClassOf(SemanticClass::kTrunk);
  m[70] = ClassOf(SemanticClass::kFoliage);
  return m;
}

std::map<uint32_t, uint8_t> ParseKittiClassMap(const std::string& text) {
  std::map<uint32_t, uint8_t> m = DefaultKittiClassMap();
  std::stringstream in(text);
  std::string entry;
  while (std::getline(in, entry, ',')) {
    if (entry.empty()) continue;
    const size_t colon = entry.find(':');
    if (colon == std::string::npos) throw Error("kitti class map: \"" + entry + "\": expected id:class");
    uint32_t id = 0;
    try {
      size_t used = 0;
      const unsigned long v = std::stoul(entry.substr(0, colon), &used);
      if (used != colon || v > 0xFFFFu) throw Error("");
      id = static_cast<uint32_t>(v);
    } catch (const std::exception&) {
      throw Error("kitti class map: \"" + entry + "\": id must be an integer 0..65535");
    }
    m[id] = ClassByName(entry.substr(colon + 1), entry);
  }
  return m;
}

std::string LabelledSourceKind(const std::string& path) {
  const fs::path dir(path);
  std::error_code ec;
  if (!fs::exists(dir, ec)) throw Error(path + ": not found");
  if (fs::is_directory(dir / "velodyne", ec) && fs::is_directory(dir / "labels", ec)) return "semantickitti";
  if (fs::exists(dir / kTruthLabels, ec)) return "simulated";
  if (fs::is_directory(dir, ec) && !CloudScans(dir).empty()) return "clouds";
  throw Error(path + ": not a labelled source (expected a `forestinv simulate` folder with " + kTruthLabels +
              ", a SemanticKITTI sequence with velodyne/ and labels/, or a folder of labelled PCD/LAS/PLY scans)");
}

void ReadLabelledScans(const std::string& path, const config::InputOptions& input, int stride,
                       const std::map<uint32_t, uint8_t>& kitti_classes,
                       const std::function<void(const LabelledScan&)>& on_scan) {
  if (stride < 1) throw Error("labelled scans: stride must be >= 1");
  const std::string kind = LabelledSourceKind(path);
  if (kind == "semantickitti") {
    ReadKitti(path, stride, kitti_classes, on_scan);
  } else if (kind == "clouds") {
    ReadClouds(path, stride, on_scan);
  } else {
    ReadSimulated(path, input, stride, on_scan);
  }
}

size_t CountLabelledScans(const std::string& path, const config::InputOptions& input) {
  const std::string kind = LabelledSourceKind(path);
  if (kind == "semantickitti") return KittiScans(path).size();
  if (kind == "clouds") return CloudScans(path).size();
  auto reader = io::OpenSurvey(SimulatedLog(path), ScanInput(input));
  for (const auto& t : reader->Summary().topics) {
    if (t.name == reader->Summary().lidar_topic) return t.message_count;
  }
  return 0;
}

}  // namespace forestinv::pipeline
