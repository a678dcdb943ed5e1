#include "forestinv/pipeline/simulate.hpp"

#include <tbb/global_control.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>

#include "forestinv/config/sectioned_config.hpp"
#include "forestinv/core/error.hpp"
#include "forestinv/core/logging.hpp"
#include "forestinv/core/progress.hpp"
#include "forestinv/core/xyz_qxyzw.hpp"
#include "forestinv/io/cloud_file.hpp"
#include "forestinv/io/geotiff.hpp"
#include "forestinv/io/pointcloud2_encode.hpp"
#include "forestinv/io/ros2_writer.hpp"
#include "forestinv/io/rosbag_writer.hpp"
#include "forestinv/io/tum.hpp"
#include "forestinv/pipeline/runner.hpp"
#include "forestinv/pipeline/sensor_presets.hpp"
#include "forestinv/pipeline/sim_truth_writer.hpp"
#include "forestinv/pipeline/work_dir.hpp"
#include "forestinv/sim/forest_scene.hpp"
#include "forestinv/sim/gnss_synth.hpp"
#include "forestinv/sim/imu_synth.hpp"
#include "forestinv/sim/lidar_model.hpp"
#include "forestinv/sim/platform_trajectory.hpp"
#include "forestinv/sim/ray_caster.hpp"
#include "forestinv/sim/survey_sim.hpp"
#include "forestinv/sim/terrain.hpp"

namespace fs = std::filesystem;

namespace forestinv::pipeline {
namespace {

// Independent seeds per component, so changing e.g. the IMU noise does not
// move a single tree.
enum SeedSalt : uint64_t { kSceneSalt = 1, kForestSalt = 2, kPathSalt = 3, kImuSalt = 4, kScanSalt = 5, kGnssSalt = 6 };
uint64_t SubSeed(uint64_t seed, SeedSalt salt) { return seed * 0x9E3779B97F4A7C15ULL + salt; }

// Clearance between the platform path and any stem: a vehicle ~0.8 m wide
// needs more room than a walker.
double KeepOutRadius(const config::PlatformOptions& platform) {
  return platform.kind == "vehicle" ? 1.2 : 0.8;
}

io::DriverLayout LayoutForSensor(const std::string& model) {
  if (model == "mid360") return io::DriverLayout::kLivoxRos2Driver;
  if (model == "vlp16") return io::DriverLayout::kVelodyne;
  if (model == "os1-64") return io::DriverLayout::kOuster;
  throw Error("sensor.model: unknown model \"" + model + "\"");
}

// Adds one frame's points to the truth map, placed in the world with the true
// pose at each point's own time.
void AppendToTruthMap(const sim::SimFrame& frame, const sim::Trajectory& trajectory,
                      const Eigen::Isometry3d& imu_from_lidar, PointCloud* map) {
  auto& cls = map->AddField("label", FieldType::kUInt8);
  auto& tree = map->AddField("tree_id", FieldType::kInt32);
  auto& intensity = map->AddField("intensity", FieldType::kFloat32);
  auto& frame_index = map->AddField("scan_index", FieldType::kUInt32);
  for (const auto& p : frame.points) {
    const double t = frame.start_time_s + p.time_offset_ns * 1e-9;
    const Eigen::Isometry3d world_from_lidar = trajectory.StateAt(t).world_from_body * imu_from_lidar;
    map->xyz.push_back(world_from_lidar * p.xyz_lidar_m.cast<double>());
    cls.push_back(static_cast<double>(p.semantic_class));
    tree.push_back(p.tree_id);
    intensity.push_back(p.intensity);
    frame_index.push_back(static_cast<double>(frame.frame_index));
  }
}

io::ScanPoints ToScanPoints(const sim::SimFrame& frame, int64_t stamp_ns) {
  io::ScanPoints scan;
  scan.stamp_ns = stamp_ns;
  scan.frame_id = "lidar";
  const size_t n = frame.points.size();
  scan.xyz_m.reserve(n);
  scan.intensity.reserve(n);
  scan.time_offset_ns.reserve(n);
  scan.ring.reserve(n);
  scan.tag.reserve(n);
  for (const auto& p : frame.points) {
    scan.xyz_m.push_back(p.xyz_lidar_m);
    scan.intensity.push_back(p.intensity);
    scan.time_offset_ns.push_back(p.time_offset_ns);
    scan.ring.push_back(p.ring);
    scan.tag.push_back(p.tag);
  }
  return scan;
}

io::LabelPoints ToLabelPoints(const sim::SimFrame& frame) {
  io::LabelPoints labels;
  labels.xyz_m.reserve(frame.points.size());
  for (const auto& p : frame.points) {
    labels.xyz_m.push_back(p.xyz_lidar_m);
    labels.label.push_back(static_cast<uint8_t>(p.semantic_class));
    labels.tree_id.push_back(p.tree_id);
  }
  return labels;
}

// The survey log in the chosen format; the same calls for each.
class SurveyLogWriter {
 public:
  SurveyLogWriter(const fs::path& dir, SurveyFormat format) {
    if (format == SurveyFormat::kRos1Bag) {
      ros1_ = std::make_unique<io::RosbagWriter>((dir / SurveyLogName(format)).string(), io::BagCompression::kLz4);
      return;
    }
    io::Ros2WriterOptions o;
    o.storage = format == SurveyFormat::kMcap ? io::Ros2Storage::kMcap : io::Ros2Storage::kSqlite3;
    ros2_ = std::make_unique<io::Ros2BagWriter>((dir / SurveyLogName(format)).string(), o);
  }
  void WriteImu(const std::string& topic, int64_t receive_ns, const ImuSample& s, double scale) {
    if (ros1_) ros1_->WriteImu(topic, receive_ns, s, scale, "imu");
    if (ros2_) ros2_->WriteImu(topic, receive_ns, s, scale, "imu");
  }
  void WriteNavSatFix(const std::string& topic, int64_t receive_ns, const GnssFix& fix) {
    if (ros1_) ros1_->WriteNavSatFix(topic, receive_ns, fix, "gnss");
    if (ros2_) ros2_->WriteNavSatFix(topic, receive_ns, fix, "gnss");
  }
  void WritePointCloud2(const std::string& topic, int64_t receive_ns, const io::EncodedCloud& c, int64_t stamp_ns) {
    if (ros1_) ros1_->WritePointCloud2(topic, receive_ns, c, stamp_ns, "lidar");
    if (ros2_) ros2_->WritePointCloud2(topic, receive_ns, c, stamp_ns, "lidar");
  }
  void Close() {
    if (ros1_) ros1_->Close();
    if (ros2_) ros2_->Close();
  }

 private:
  std::unique_ptr<io::RosbagWriter> ros1_;
  std::unique_ptr<io::Ros2BagWriter> ros2_;
};

}  // namespace

SurveyFormat ParseSurveyFormat(const std::string& name) {
  if (name == "bag") return SurveyFormat::kRos1Bag;
  if (name == "mcap") return SurveyFormat::kMcap;
  if (name == "db3") return SurveyFormat::kDb3;
  throw Error("--format " + name + ": unknown survey format (choose bag, mcap or db3)");
}

std::string SurveyLogName(SurveyFormat format) { return format == SurveyFormat::kRos1Bag ? "survey.bag" : "survey"; }

SimTopics TopicsForSensor(const std::string& model) {
  if (model == "mid360") return {"/livox/lidar", "/livox/imu", "/forestinv/truth_labels"};
  if (model == "vlp16") return {"/velodyne_points", "/imu/data", "/forestinv/truth_labels"};
  if (model == "os1-64") return {"/ouster/points", "/ouster/imu", "/forestinv/truth_labels"};
  throw Error("sensor.model: unknown model \"" + model + "\"");
}

std::string FindSimPreset(const std::string& name_or_path) {
  if (fs::is_regular_file(name_or_path)) return name_or_path;
  std::vector<fs::path> dirs;
  for (const auto& d : ConfigDirs()) dirs.push_back(fs::path(d) / "sim");
  std::vector<std::string> known;
  for (const auto& d : dirs) {
    const fs::path p = d / (name_or_path + ".json");
    if (fs::is_regular_file(p)) return p.lexically_normal().string();
    std::error_code ec;
    for (const auto& e : fs::directory_iterator(d, ec)) {
      if (e.path().extension() == ".json") known.push_back(e.path().stem().string());
    }
  }
  std::sort(known.begin(), known.end());
  known.erase(std::unique(known.begin(), known.end()), known.end());
  std::string list;
  for (const auto& k : known) list += (list.empty() ? "" : ", ") + k;
  throw Error("--preset " + name_or_path + ": no such preset or file (presets: " +
              (list.empty() ? "none found" : list) + ")");
}

SimulateResult Simulate(const config::SimConfig& config, const std::string& out_dir, bool overwrite,
                        SurveyFormat format) {
  const auto t0 = std::chrono::steady_clock::now();
  if (fs::exists(out_dir) && !overwrite) {
    throw Error(out_dir + ": already exists (use --overwrite to replace it)");
  }
  const fs::path tmp = fs::path(out_dir).lexically_normal().string() + ".tmp-" + std::to_string(getpid());
  fs::remove_all(tmp);
  fs::create_directories(tmp);
  tbb::global_control threads(tbb::global_control::max_allowed_parallelism,
                              static_cast<size_t>(ResolveThreads(config.run.threads)));
  const uint64_t seed = config.run.seed;
  SimulateResult result;
  try {
    spdlog::info("simulate: building the scene ({} × {} m, {} stems/ha)", config.scene.plot_size_x_m,
                 config.scene.plot_size_y_m, config.scene.density_stems_per_ha);
    const sim::Terrain terrain(config.scene, SubSeed(seed, kSceneSalt));
    const auto path_xy = sim::PlatformPathXY(config.platform, config.scene.plot_size_x_m,
                                             config.scene.plot_size_y_m);
    sim::ForestScene forest = sim::GenerateForest(config.scene, terrain, path_xy,
                                                  KeepOutRadius(config.platform), SubSeed(seed, kForestSalt));
    const auto trajectory = sim::MakePlatformTrajectory(
        config.platform, config.scene.plot_size_x_m, config.scene.plot_size_y_m,
        [&](double x, double y) { return terrain.HeightAt(x, y); }, SubSeed(seed, kPathSalt));
    const sim::RayCaster caster(forest.geometry);
    const auto model = sim::MakeLidarModel(config.sensor);
    const std::vector<ImuSample> imu = sim::SynthesizeImu(
        *trajectory, config.imu, sim::kStandardGravityMs2, SubSeed(seed, kImuSalt), config.run.start_stamp_ns);
    const std::vector<GnssFix> gnss =
        config.gnss.enabled ? sim::SynthesizeGnss(*trajectory, config.gnss, SubSeed(seed, kGnssSalt),
                                                  config.run.start_stamp_ns)
                            : std::vector<GnssFix>{};
    for (const auto& t : forest.trees) result.trees += t.sapling ? 0 : 1;
    spdlog::info("simulate: {} primitives, {} trees, {:.0f} s survey", forest.geometry.NumPrimitives(),
                 result.trees, trajectory->DurationS());

    const SimTopics topics = TopicsForSensor(config.sensor.model);
    const io::DriverLayout layout = LayoutForSensor(config.sensor.model);
    const double accel_scale = sim::AccelUnitScale(config.imu.accel_unit);
    // The LiDAR clock runs behind the IMU clock by lidar_time_offset_s.
    const int64_t lidar_clock_shift_ns = -static_cast<int64_t>(std::llround(config.sensor.lidar_time_offset_s * 1e9));
    const Eigen::Isometry3d imu_from_lidar = IsometryFromXyzQxyzw(config.sensor.imu_from_lidar_xyz_qxyzw);
    const double frame_period_s = 1.0 / config.sensor.frame_rate_hz;

    SurveyLogWriter bag(tmp, format);
    // Truth labels go to a sidecar bag, so the survey log is exactly what a real
    // survey would be and no stage can read the answers by accident.
    io::RosbagWriter label_bag((tmp / "truth_labels.bag").string(), io::BagCompression::kLz4);
    size_t next_imu = 0, next_gnss = 0;
    PointCloud truth_map;
    const int64_t num_frames = sim::NumSurveyFrames(*trajectory, *model);
    Progress progress("simulate", static_cast<uint64_t>(num_frames), "frames");
    const sim::SurveyStats stats = sim::SimulateScans(
        caster, forest.geometry, *trajectory, *model, config.sensor, SubSeed(seed, kScanSalt), &forest.trees,
        [&](const sim::SimFrame& frame) {
          const int64_t frame_start_ns = config.run.start_stamp_ns + std::llround(frame.start_time_s * 1e9);
          const int64_t frame_end_ns = frame_start_ns + std::llround(frame_period_s * 1e9);
          // IMU up to the end of the sweep first: a driver publishes a frame once it is complete.
          while (next_imu < imu.size() && imu[next_imu].stamp_ns <= frame_end_ns) {
            bag.WriteImu(topics.imu, imu[next_imu].stamp_ns, imu[next_imu], accel_scale);
            ++next_imu;
          }
          while (next_gnss < gnss.size() && gnss[next_gnss].stamp_ns <= frame_end_ns) {
            bag.WriteNavSatFix(topics.gnss, gnss[next_gnss].stamp_ns, gnss[next_gnss]);
            ++next_gnss;
          }
          const int64_t stamp_ns = frame_start_ns + lidar_clock_shift_ns;
          const io::EncodedCloud cloud = io::EncodeScan(ToScanPoints(frame, stamp_ns), layout);
          bag.WritePointCloud2(topics.lidar, frame_end_ns, cloud, stamp_ns);
          label_bag.WritePointCloud2(topics.labels, frame_end_ns, io::EncodeLabels(ToLabelPoints(frame)), stamp_ns,
                               "lidar");
          if (config.run.write_truth_map) AppendToTruthMap(frame, *trajectory, imu_from_lidar, &truth_map);
          progress.Advance();
        },
        sim::Wind{config.scene.wind_sway_m, config.scene.wind_period_s});
    for (; next_imu < imu.size(); ++next_imu) {
      bag.WriteImu(topics.imu, imu[next_imu].stamp_ns, imu[next_imu], accel_scale);
    }
    for (; next_gnss < gnss.size(); ++next_gnss) bag.WriteNavSatFix(topics.gnss, gnss[next_gnss].stamp_ns, gnss[next_gnss]);
    bag.Close();
    label_bag.Close();
    progress.Finish();

    std::vector<io::StampedPose> poses;
    poses.reserve(imu.size());
    for (const auto& s : imu) {
      const double t = (s.stamp_ns - config.run.start_stamp_ns) * 1e-9;
      poses.push_back({s.stamp_ns, trajectory->StateAt(t).world_from_body});
    }
    io::WriteTum((tmp / "trajectory.tum").string(), poses);
    // The world frame is the ENU frame at gnss.origin_* (with or without fixes written).
    const LocalTangentFrame world(
        {config.gnss.origin_latitude_deg, config.gnss.origin_longitude_deg, config.gnss.origin_altitude_m});
    WriteTruthTrees((tmp / "trees.csv").string(), forest.trees, world);
    WriteTruthSaplings((tmp / "saplings.csv").string(), forest.trees, world);
    io::WriteGeoTiff((tmp / "dem.tif").string(), SampleTruthDem(terrain, 0.5));
    if (config.run.write_truth_map) io::WritePointCloud((tmp / "truth_map.pcd").string(), truth_map);
    WriteFileAtomic((tmp / "sim_config.json").string(), config::SectionsToJson(config).dump(2) + "\n");

    result.frames = stats.num_frames;
    result.points = stats.num_points;
    result.rays = stats.num_beams;
    result.imu_samples = static_cast<int64_t>(imu.size());
    result.survey_duration_s = trajectory->DurationS();
  } catch (...) {
    std::error_code ec;
    fs::remove_all(tmp, ec);
    throw;
  }
  std::error_code ec;
  fs::remove_all(out_dir, ec);
  fs::rename(tmp, out_dir, ec);
  if (ec) throw Error(out_dir + ": cannot move the finished survey into place (" + ec.message() + ")");
  result.elapsed_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return result;
}

}  // namespace forestinv::pipeline
