#include "forestinv/odometry/lidar_inertial_odometry.hpp"

#include <malloc.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <deque>
#include <memory>
#include <mutex>
#include <unordered_map>

#include <fmt/format.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_invoke.h>

#include "forestinv/core/error.hpp"
#include "forestinv/core/semantic_class.hpp"
#include "forestinv/io/message_prefetch.hpp"
#include "forestinv/io/tum.hpp"
#include "forestinv/odometry/back_end.hpp"
#include "forestinv/odometry/cube_budget.hpp"
#include "forestinv/odometry/deskew.hpp"
#include "forestinv/odometry/ikd_tree.hpp"
#include "forestinv/odometry/imu_propagation.hpp"
#include "forestinv/odometry/scan_registration.hpp"
#include "forestinv/odometry/so3.hpp"
#include "forestinv/odometry/tiled_map.hpp"
#include "forestinv/odometry/voxel_grid.hpp"

namespace forestinv::odometry {

namespace {

// Whether one of point i's registration neighbours lies in p's map voxel at
// least as near its centre as p. Then the ikd-tree's downsampled insertion
// would drop p anyway (the cube's occupant only ever gets more central), so
// it is not offered: FAST-LIO2's shortcut, which spares most points of a
// revisited area their box search. The map is the same as without it.
bool VoxelHasMoreCentralNeighbour(const Eigen::Vector3f& p, const MapNeighbours& nearest, size_t i, double voxel_m) {
  if (i >= nearest.count.size() || nearest.count[i] == 0) return false;
  const float voxel = static_cast<float>(voxel_m);
  const Eigen::Vector3f cube = (p / voxel).array().floor().matrix();  // the tree's cube of p
  const Eigen::Vector3f centre = cube * voxel + Eigen::Vector3f::Constant(0.5f * voxel);
  const float d_new = (p - centre).squaredNorm();
  for (size_t j = 0; j < nearest.count[i]; ++j) {
    const Eigen::Vector3f& q = nearest.points[i * nearest.k + j];
    const bool inside = (q / voxel).array().floor().matrix() == cube;
    if (inside && (q - centre).squaredNorm() <= d_new) return true;
  }
  return false;
}

// Whether all of point i's registration neighbours (the plane_neighbours it
// was registered with) lie within radius_m of p: its neighbourhood is mapped
// densely enough (odometry.map_dense_radius_m).
bool NeighbourhoodMapped(const Eigen::Vector3f& p, const MapNeighbours& nearest, size_t i, double radius_m) {
  if (radius_m <= 0 || i >= nearest.count.size() || nearest.k == 0 || nearest.count[i] < nearest.k) return false;
  const float r2 = static_cast<float>(radius_m * radius_m);
  for (size_t j = 0; j < nearest.count[i]; ++j) {
    if ((nearest.points[i * nearest.k + j] - p).squaredNorm() > r2) return false;
  }
  return true;
}

// At most `most` of `points` (0: all), evenly spaced (every size/most-th, in
// their order): `points` itself when it has no more, else *subset, filled.
const std::vector<Eigen::Vector3d>& EvenSubset(const std::vector<Eigen::Vector3d>& points, size_t most,
                                               std::vector<Eigen::Vector3d>* subset) {
  const size_t n = points.size();
  if (most == 0 || n <= most) return points;
  subset->resize(most);
  // Point i*n/most starts the i-th of `most` equal strides.
  for (size_t i = 0; i < most; ++i) (*subset)[i] = points[(i * n + most - 1) / most];
  return *subset;
}

// The classes labelled scans gave each voxel of the map frame, for the
// unlabelled scans between them (odometry.scan_labels_stride).
constexpr double kLabelVoxelM = 0.25;

class LabelVoxels {
 public:
  explicit LabelVoxels(double voxel_m) : voxel_m_(voxel_m) {}
  bool empty() const { return votes_.empty(); }
  void Vote(const Eigen::Vector3d& world, uint8_t label) {
    if (label >= kNumSemanticClasses) return;
    uint16_t& c = votes_[VoxelKey(world, voxel_m_)][label];
    if (c < UINT16_MAX) ++c;
  }
  // Whether most votes of world's voxel were foliage; a voxel without votes
  // goes by its 26 neighbours (any mostly foliage): leaves swaying out of
  // the voxels they were seen in are still leaves.
  bool Foliage(const Eigen::Vector3d& world) const {
    const uint64_t key = VoxelKey(world, voxel_m_);
    const int verdict = MostlyFoliage(key);
    if (verdict >= 0) return verdict == 1;
    for (int dx = -1; dx <= 1; ++dx) {
      for (int dy = -1; dy <= 1; ++dy) {
        for (int dz = -1; dz <= 1; ++dz) {
          if (MostlyFoliage(Neighbour(key, dx, dy, dz)) == 1) return true;
        }
      }
    }
    return false;
  }

 private:
  // The key of the voxel (dx, dy, dz) away: VoxelKey packs 21 bits per axis, x highest.
  static uint64_t Neighbour(uint64_t key, int dx, int dy, int dz) {
    return key + (static_cast<uint64_t>(int64_t{dx}) << 42) + (static_cast<uint64_t>(int64_t{dy}) << 21) +
           static_cast<uint64_t>(int64_t{dz});
  }
  // 1 mostly foliage, 0 not, -1 no votes.
  int MostlyFoliage(uint64_t key) const {
    const auto it = votes_.find(key);
    if (it == votes_.end()) return -1;
    uint32_t total = 0;
    for (const uint16_t c : it->second) total += c;
    return 2u * it->second[static_cast<size_t>(SemanticClass::kFoliage)] > total ? 1 : 0;
  }
  double voxel_m_;
  std::unordered_map<uint64_t, std::array<uint16_t, kNumSemanticClasses>> votes_;
};

Eigen::Isometry3d Pose(const NavState& x) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() = x.world_from_body;
  t.translation() = x.position_m;
  return t;
}

PoseSample SampleOf(const NavState& x) {
  PoseSample s;
  s.stamp_ns = x.stamp_ns;
  s.world_from_body = x.world_from_body;
  s.position_m = x.position_m;
  s.velocity_m_s = x.velocity_m_s;
  return s;
}

// Beyond this without an IMU sample the filter coasts: constant velocity and
// turn rate instead of the last reading held (200 Hz IMUs sample every 5 ms).
constexpr int64_t kCoastAfterNs = 50'000'000;

// The registration map's tiles (tiled_map.hpp): ~8 m, a whole number of map
// voxels so that no voxel straddles two tiles.
double MapTileSize(double map_voxel_m) { return map_voxel_m * std::max(1.0, std::round(8.0 / map_voxel_m)); }

class Odometry {
 public:
  Odometry(const config::OdometryOptions& options, const Eigen::Isometry3d& imu_from_lidar, bool lidar_only,
           bool use_labels, const std::string& spill_dir)
      : o_(options), imu_from_lidar_(imu_from_lidar), lidar_only_(lidar_only), use_labels_(use_labels),
        noise_(ImuNoise::FromOptions(options)),
        init_(options),
        map_(MapTileSize(options.map_voxel_m)),
        map_budget_(options.map_cube_m, static_cast<uint32_t>(options.map_cube_points)),
        output_map_(options.output_voxel_m, options.map_cube_m, static_cast<uint32_t>(options.output_cube_points)),
        keyframe_clouds_(spill_dir),
        registration_options_(options) {
    result_.lidar_only = lidar_only;
    // Without the IMU the prediction can be several centimetres off (a bump):
    // registration gets more iterations to get there.
    if (lidar_only) registration_options_.max_iterations = std::max(options.max_iterations, 15);
  }

  void Add(io::LogMessage& message) {
    if (message.kind == io::LogMessage::Kind::kGnss) {
      gnss_fixes_.push_back(message.gnss);
      return;
    }
    if (lidar_only_) {
      if (message.kind == io::LogMessage::Kind::kScan) ProcessLidarOnly(message.scan);
      return;
    }
    if (message.kind == io::LogMessage::Kind::kImu) {
      imu_log_.push_back({message.imu.stamp_ns, message.imu.gyro_rad_s});
      if (initialised_) {
        result_.longest_imu_gap_s =
            std::max(result_.longest_imu_gap_s, (message.imu.stamp_ns - imu_log_[imu_log_.size() - 2].stamp_ns) * 1e-9);
      }
      if (!initialised_) {
        if (init_.Add(message.imu)) {
          Initialise(message.imu);
          MapStillScans();
        }
        return;
      }
      imu_.push_back(message.imu);
    } else if (message.kind == io::LogMessage::Kind::kScan) {
      if (!initialised_) {
        // Kept: if the interval proves still, these scans were taken at the initial pose.
        still_scans_.push_back(std::move(message.scan));
        return;
      }
      if (message.scan.stamp_ns < x_.stamp_ns) {
        ++result_.scans_before_init;
        return;
      }
      const int64_t end_ns = ScanEndStamp(message.scan);
      scans_.push_back({std::move(message.scan), end_ns});
    }
    while (!scans_.empty() && !imu_.empty() && imu_.back().stamp_ns >= scans_.front().end_ns) {
      ProcessFront();
    }
  }

  // started: when the first message came (for the front-end's wall time).
  OdometryResult Finish(std::chrono::steady_clock::time_point started) {
    while (!scans_.empty()) ProcessFront();
    UpdateMaps();
    CloseKeyframeCloud();
    result_.init = init_.Result();
    // The registration map is done with (the back-end registers keyframe
    // clouds): freed before the output map is copied out, which lowers the
    // stage's peak memory by the tree's size.
    map_ = TiledMap(MapTileSize(o_.map_voxel_m));
    std::vector<int64_t> scan_stamps_ns;  // by scan index
    scan_stamps_ns.reserve(result_.trajectory.size());
    for (const auto& pose : result_.trajectory) scan_stamps_ns.push_back(pose.stamp_ns);
    result_.map = output_map_.ToCloud(o_.output_min_hit_fraction, &result_.map_rarely_hit_dropped, &scan_stamps_ns);
    result_.map_refused = output_map_.refused();
    output_map_ = VoxelMap(o_.output_voxel_m);
    result_.map_budget_refused = map_budget_.refused();
    result_.front_end_trajectory = result_.trajectory;
    const auto t1 = std::chrono::steady_clock::now();
    if (!lidar_only_) CheckTimeOffset();
    const auto t2 = std::chrono::steady_clock::now();
    RunBackEnd();
    const auto t3 = std::chrono::steady_clock::now();
    result_.front_end_s = std::chrono::duration<double>(t1 - started).count();
    result_.time_offset_check_s = std::chrono::duration<double>(t2 - t1).count();
    result_.back_end_s = std::chrono::duration<double>(t3 - t2).count();
    return std::move(result_);
  }

  OdometryProgress progress;

 private:
  void Initialise(const ImuSample& last) {
    const ImuInit& init = init_.Result();
    x_.stamp_ns = init.stamp_ns;
    x_.world_from_body = init.world_from_body;
    x_.gyro_bias_rad_s = init.gyro_bias_rad_s;
    gravity_ = Eigen::Vector3d(0, 0, -init.gravity_m_s2);
    p_.setZero();
    p_.block<3, 3>(kPos, kPos).diagonal().setConstant(1e-8);
    p_.block<3, 3>(kVel, kVel).diagonal().setConstant(1e-6);
    // Roll and pitch carry the accelerometer bias's tilt (b_a / g); yaw is the map's choice.
    const double tilt = o_.accel_bias_prior_m_s2 / init.gravity_m_s2;
    p_.block<3, 3>(kRot, kRot).diagonal() << tilt * tilt, tilt * tilt, 1e-8;
    // The still interval measured the gyro bias to its standard error; the
    // option is a floor (the bias also wanders).
    const double bg_sigma = std::max(o_.gyro_bias_prior_rad_s,
                                     init.gyro_rms_rad_s / std::sqrt(static_cast<double>(init.num_samples)));
    p_.block<3, 3>(kGyroBias, kGyroBias).diagonal().setConstant(bg_sigma * bg_sigma);
    p_.block<3, 3>(kAccelBias, kAccelBias).diagonal().setConstant(o_.accel_bias_prior_m_s2 * o_.accel_bias_prior_m_s2);
    last_imu_ = last;
    initialised_ = true;
  }

  // The scans taken during the still interval: the platform stood at the
  // initial pose, so they go into the map as they are, without registration.
  // A dense first map (a second of a MID360's rosette instead of one sweep)
  // keeps the first registrations from pulling the state — one sparse sweep's
  // planes are biased, and the filter would read that bias as a gyro bias.
  void MapStillScans() {
    const int64_t first_imu = init_.FirstStamp();
    for (Scan& scan : still_scans_) {
      if (scan.stamp_ns < first_imu) {
        ++result_.scans_before_init;
      } else if (ScanEndStamp(scan) <= x_.stamp_ns) {
        ProcessScan(scan, /*still=*/true);
      } else {
        const int64_t end_ns = ScanEndStamp(scan);
        scans_.push_back({std::move(scan), end_ns});
      }
    }
    still_scans_.clear();
  }

  // Propagates to end_ns through the buffered IMU samples, recording the poses.
  void PropagateTo(int64_t end_ns, std::vector<PoseSample>* samples) {
    samples->assign(1, SampleOf(x_));
    auto step = [&](const Eigen::Vector3d& gyro, const Eigen::Vector3d& accel, int64_t to_ns) {
      samples->back().rates = Propagate(gyro, accel, to_ns, gravity_, noise_, &x_, &p_);
      samples->push_back(SampleOf(x_));
      samples->back().rates = samples->at(samples->size() - 2).rates;
    };
    while (!imu_.empty() && imu_.front().stamp_ns <= end_ns) {
      const ImuSample s = imu_.front();
      imu_.pop_front();
      if (s.stamp_ns > x_.stamp_ns) {
        if (s.stamp_ns - last_imu_.stamp_ns > kCoastAfterNs) {
          // The first sample after a gap: the reading before the gap says nothing about now.
          step(s.gyro_rad_s, s.accel_m_s2, s.stamp_ns);
        } else {
          // Mean of the step's two samples: second-order accurate for smooth motion.
          step(0.5 * (last_imu_.gyro_rad_s + s.gyro_rad_s), 0.5 * (last_imu_.accel_m_s2 + s.accel_m_s2), s.stamp_ns);
        }
      }
      last_imu_ = s;
    }
    if (end_ns <= x_.stamp_ns) return;
    if (end_ns - last_imu_.stamp_ns <= kCoastAfterNs) {
      step(last_imu_.gyro_rad_s, last_imu_.accel_m_s2, end_ns);
      return;
    }
    // An IMU dropout: coast with the turn rate of the last reading and the
    // specific force of constant velocity (gravity and the bias only), and let
    // the covariance grow as in LiDAR-only mode, so that registration, not the
    // stale prediction, decides the pose.
    const double dt_s = (end_ns - x_.stamp_ns) * 1e-9;
    const Eigen::Vector3d still_accel = x_.world_from_body.transpose() * (-gravity_) + x_.accel_bias_m_s2;
    step(last_imu_.gyro_rad_s, still_accel, end_ns);
    InflatePoseCovariance(dt_s / 0.1);
  }

  // Adds the LiDAR-only prediction noise, `scans` scan periods' worth.
  void InflatePoseCovariance(double scans) {
    const double sm = o_.lidar_only_prediction_sigma_m, sr = o_.lidar_only_prediction_sigma_deg * M_PI / 180.0;
    p_.block<3, 3>(kPos, kPos).diagonal().array() += sm * sm * scans;
    p_.block<3, 3>(kRot, kRot).diagonal().array() += sr * sr * scans;
    p_.block<3, 3>(kVel, kVel).diagonal().array() += sm * sm * scans;  // (σ per second)²
  }

  // LiDAR-only: the first scan defines the map frame; each later one is
  // predicted with the velocity and turn rate between the last two scan poses
  // (constant velocity) and registered with the prediction as a loose prior.
  void ProcessLidarOnly(const Scan& scan) {
    const int64_t end_ns = ScanEndStamp(scan);
    if (!initialised_) {
      x_ = NavState();
      x_.stamp_ns = end_ns;
      initialised_ = true;
      ProcessScan(scan, /*still=*/true);
      return;
    }
    if (end_ns <= x_.stamp_ns) return;  // out of order or a duplicate
    const NavState before = x_;
    PoseSample s = SampleOf(x_);
    s.rates.omega_body_rad_s = lidar_only_omega_rad_s_;
    std::vector<PoseSample> samples{s};
    const Eigen::Isometry3d predicted = BodyPoseAt(samples, end_ns);
    x_.stamp_ns = end_ns;
    x_.world_from_body = predicted.linear();
    x_.position_m = predicted.translation();
    p_ = Covariance15::Identity() * 1e-6;
    p_.block<3, 3>(kPos, kPos).setZero();
    p_.block<3, 3>(kRot, kRot).setZero();
    p_.block<3, 3>(kVel, kVel).setZero();
    InflatePoseCovariance(1.0);
    ProcessScan(scan, /*still=*/false, &samples);
    const double dt_s = (end_ns - before.stamp_ns) * 1e-9;
    x_.velocity_m_s = (x_.position_m - before.position_m) / dt_s;
    lidar_only_omega_rad_s_ = LogSO3(before.world_from_body.transpose() * x_.world_from_body) / dt_s;
  }

  void ProcessFront() {
    const Scan scan = std::move(scans_.front().scan);
    scans_.pop_front();
    ProcessScan(scan, /*still=*/false);
  }

  // A scan after deskewing, range cut and downsampling: what registration and
  // the maps take.
  struct PreparedScan {
    ScanDiagnostics d;
    std::vector<Eigen::Vector3d> kept;  // body frame, in range (the output map's points)
    std::vector<double> kept_intensity;
    std::vector<float> kept_range;
    std::vector<float> kept_time;    // seconds from the scan's end stamp (d.stamp_ns)
    std::vector<uint16_t> kept_ring;  // when the scan has rings (or Livox lines)
    std::vector<uint8_t> kept_label;      // when labelled scans vote (scan_labels_stride > 1)
    std::vector<Eigen::Vector3d> sparse;  // voxel centroids of kept (or of its non-foliage)
  };

  // A registered scan's map updates, made while the next scan is prepared
  // (which reads neither map): the same maps as right away, since nothing
  // searches the registration map before the next registration.
  struct PendingMapUpdate {
    bool pending = false;
    size_t diagnostics_index = 0;
    Eigen::Isometry3d world_from_body = Eigen::Isometry3d::Identity();
    std::vector<Eigen::Vector3f> world;  // the registration map's new points, world frame
    PreparedScan scan;                   // its body-frame points for the output map and keyframe cloud
  };

  // `predicted`: the poses over the sweep when the caller predicted them (LiDAR-only).
  void ProcessScan(const Scan& scan, bool still, const std::vector<PoseSample>* predicted = nullptr) {
    const auto t0 = std::chrono::steady_clock::now();
    PreparedScan s;
    tbb::parallel_invoke([&] { UpdateMaps(); }, [&] { s = Prepare(scan, still, predicted); });
    ScanDiagnostics& d = s.d;
    // With max_registration_points, only this subset is registered and goes
    // into the map: inserting the rest cost as much as registering them, and
    // a dense scanner's subset alone maps as densely as a sparser scanner.
    std::vector<Eigen::Vector3d> subset;
    const std::vector<Eigen::Vector3d>& registered =
        EvenSubset(s.sparse, static_cast<size_t>(o_.max_registration_points), &subset);
    d.registered_points = registered.size();
    MapNeighbours nearest;
    if (!still && map_.size() > 0) {
      const RegistrationResult r = RegisterScan(registered, map_, registration_options_, &x_, &p_, &nearest);
      d.inliers = r.num_inliers;
      d.rms_residual_m = r.rms_residual_m;
      d.degeneracy = r.degeneracy;
      d.iterations = r.iterations;
      d.converged = r.converged;
    }
    const Eigen::Isometry3d world_from_body = Pose(x_);
    PendingMapUpdate& u = pending_;
    // The points placed and checked on both threads, then kept in order.
    std::vector<Eigen::Vector3f> placed(registered.size());
    std::vector<uint8_t> offer(registered.size());
    tbb::parallel_for(tbb::blocked_range<size_t>(0, registered.size(), 2048), [&](const tbb::blocked_range<size_t>& r) {
      for (size_t i = r.begin(); i != r.end(); ++i) {
        placed[i] = (world_from_body * registered[i]).cast<float>();
        // The cheaper test first (four distances; the other divides by the voxel).
        offer[i] = !NeighbourhoodMapped(placed[i], nearest, i, o_.map_dense_radius_m) &&
                   !VoxelHasMoreCentralNeighbour(placed[i], nearest, i, o_.map_voxel_m);
      }
    });
    u.world.clear();
    for (size_t i = 0; i < registered.size(); ++i) {
      if (offer[i]) u.world.push_back(placed[i]);
    }
    // Votes now: the next scan's preparation reads them.
    for (size_t i = 0; i < s.kept_label.size(); ++i) label_voxels_.Vote(world_from_body * s.kept[i], s.kept_label[i]);
    if (!result_.trajectory.empty()) {
      result_.distance_m += (world_from_body.translation() - result_.trajectory.back().world_from_body.translation()).norm();
    }
    result_.trajectory.push_back({d.stamp_ns, world_from_body});
    d.time_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    result_.diagnostics.push_back(d);
    u.pending = true;
    u.diagnostics_index = result_.diagnostics.size() - 1;
    u.world_from_body = world_from_body;
    u.scan = std::move(s);
    if (progress) progress(result_.diagnostics.size());
  }

  PreparedScan Prepare(const Scan& scan, bool still, const std::vector<PoseSample>* predicted) {
    int64_t end_ns = ScanEndStamp(scan);
    std::vector<PoseSample> samples;
    if (still) {
      samples.assign(1, SampleOf(x_));  // zero rates: the initial pose at any time
    } else if (predicted != nullptr) {
      samples = *predicted;
    } else {
      end_ns = std::max(end_ns, x_.stamp_ns);
      PropagateTo(end_ns, &samples);
    }
    const std::vector<Eigen::Vector3d> body = DeskewScan(scan, samples, imu_from_lidar_, end_ns);

    PreparedScan s;
    ScanDiagnostics& d = s.d;
    d.scan_index = static_cast<uint32_t>(result_.trajectory.size());
    d.stamp_ns = end_ns;
    d.raw_points = scan.cloud.size();
    const PointField* intensity = scan.cloud.FindField(fields::kIntensity);
    const PointField* time = scan.cloud.FindField(fields::kTimeOffsetNs);
    const PointField* ring = scan.cloud.FindField(fields::kRing);
    // Semantic feedback: a labelled scan's foliage goes to the output map
    // only; between labelled scans (scan_labels_stride), the foliage is where
    // labelled scans saw it, placed with the prediction.
    const PointField* label = use_labels_ ? scan.cloud.FindField(fields::kLabel) : nullptr;
    const bool vote = label != nullptr && o_.scan_labels_stride > 1;
    const bool transfer = use_labels_ && label == nullptr && !label_voxels_.empty();
    const Eigen::Isometry3d predicted_pose = Pose(x_);
    std::vector<Eigen::Vector3d> not_foliage;
    s.kept.reserve(body.size());
    s.kept_range.reserve(body.size());
    s.kept_time.reserve(body.size());
    if (intensity != nullptr) s.kept_intensity.reserve(body.size());
    if (ring != nullptr) s.kept_ring.reserve(body.size());
    for (size_t i = 0; i < body.size(); ++i) {
      const double range = scan.cloud.xyz[i].norm();
      if (!(range >= o_.min_range_m && range <= o_.max_range_m)) continue;
      s.kept.push_back(body[i]);
      s.kept_range.push_back(static_cast<float>(range));
      if (intensity != nullptr) s.kept_intensity.push_back(intensity->values[i]);
      s.kept_time.push_back(static_cast<float>(
          (static_cast<double>(scan.stamp_ns - end_ns) + (time != nullptr ? time->values[i] : 0.0)) * 1e-9));
      if (ring != nullptr) {
        const double r = ring->values[i];
        s.kept_ring.push_back(r >= 0 && r <= 65535 ? static_cast<uint16_t>(r) : uint16_t{0});  // (NaN: 0)
      }
      bool foliage = false;
      if (label != nullptr) {
        foliage = label->values[i] == static_cast<double>(SemanticClass::kFoliage);
        if (vote) s.kept_label.push_back(static_cast<uint8_t>(label->values[i]));
      } else if (transfer) {
        foliage = label_voxels_.Foliage(predicted_pose * body[i]);
      } else {
        continue;
      }
      if (foliage) {
        ++result_.foliage_points_not_registered;
      } else {
        not_foliage.push_back(body[i]);
      }
    }
    if (transfer) ++result_.scans_labels_transferred;
    s.sparse = VoxelCentroids(label != nullptr || transfer ? not_foliage : s.kept, o_.scan_voxel_m);
    return s;
  }

  // Makes the pending map update: the registration map and the output map
  // are independent and each is filled on its own thread; the keyframe cloud
  // takes the scan too.
  void UpdateMaps() {
    PendingMapUpdate& u = pending_;
    if (!u.pending) return;
    u.pending = false;
    PreparedScan& s = u.scan;
    const uint32_t scan_index = s.d.scan_index;
    tbb::parallel_invoke(
        [&] {
          std::function<bool(const Eigen::Vector3f&)> admit;
          if (map_budget_.enabled()) admit = [this](const Eigen::Vector3f& p) { return map_budget_.Admit(p); };
          map_.InsertDownsampled(u.world, std::vector<uint32_t>(u.world.size(), scan_index), o_.map_voxel_m, admit);
          TrimMap(u.world_from_body.translation());
          result_.diagnostics[u.diagnostics_index].map_points = map_.size();
        },
        [&] {
          for (auto& p : s.kept) p = u.world_from_body * p;  // now world frame
          output_map_.Add(s.kept, s.kept_intensity, scan_index, o_.output_keep == "nearest" ? &s.kept_range : nullptr,
                          &s.kept_time, s.kept_ring.empty() ? nullptr : &s.kept_ring);
          result_.diagnostics[u.diagnostics_index].output_map_voxels = output_map_.size();
          AddKeyframe(scan_index, s.d.stamp_ns, u.world_from_body);
          const Eigen::Isometry3d keyframe_from_body = keyframe_from_world_ * u.world_from_body;
          for (const auto& p : s.sparse) keyframe_points_.push_back(keyframe_from_body * p);
        });
  }

  // Keeps the registration map to a square of map_radius_m around the platform
  // (checked when it has moved a quarter of that since the last trim).
  // position_m: the platform's, world frame.
  void TrimMap(const Eigen::Vector3d& position_m) {
    if (o_.map_radius_m <= 0) return;
    if (trimmed_once_ && (position_m - last_trim_).head<2>().norm() < 0.25 * o_.map_radius_m) return;
    trimmed_once_ = true;
    last_trim_ = position_m;
    const float big = 1e7f, r = static_cast<float>(o_.map_radius_m);
    const Eigen::Vector3f c = position_m.cast<float>();
    for (int axis = 0; axis < 2; ++axis) {
      IkdBox below{Eigen::Vector3f::Constant(-big), Eigen::Vector3f::Constant(big)};
      IkdBox above = below;
      below.max[axis] = c[axis] - r;
      above.min[axis] = c[axis] + r;
      map_.DeleteBox(below);
      map_.DeleteBox(above);
    }
    map_budget_.ForgetOutsideSquare(c, r);
  }

  void AddKeyframe(uint32_t scan_index, int64_t stamp_ns, const Eigen::Isometry3d& pose) {
    if (!result_.keyframes.empty()) {
      const Eigen::Isometry3d& last = result_.keyframes.back().world_from_body;
      const double moved = (pose.translation() - last.translation()).norm();
      const double turned = Eigen::AngleAxisd(last.linear().transpose() * pose.linear()).angle() * 180.0 / M_PI;
      if (moved < o_.keyframe_distance_m && turned < o_.keyframe_angle_deg) return;
    }
    CloseKeyframeCloud();
    result_.keyframes.push_back({scan_index, stamp_ns, pose});
    keyframe_from_world_ = pose.inverse();
  }

  // The scans since the last keyframe, in its body frame, voxelised: what loop
  // closure registers.
  void CloseKeyframeCloud() {
    if (keyframe_clouds_.size() == result_.keyframes.size()) return;  // none open
    const std::vector<Eigen::Vector3d> centroids = VoxelCentroids(keyframe_points_, o_.loop_voxel_m);
    std::vector<Eigen::Vector3f> cloud;
    cloud.reserve(centroids.size());
    for (const auto& p : centroids) cloud.push_back(p.cast<float>());
    keyframe_clouds_.Add(result_.keyframes.back().stamp_ns, result_.keyframes.back().world_from_body, cloud);
    keyframe_points_.clear();
  }

  void CheckTimeOffset() {
    if (result_.longest_imu_gap_s > 0.2) {
      result_.warnings.push_back(fmt::format(
          "the IMU stream has a gap of {:.2f} s: the odometry coasted at constant velocity through it", result_.longest_imu_gap_s));
    }
    result_.time_offset = EstimateTimeOffset(result_.front_end_trajectory, imu_log_, init_.Result().gyro_bias_rad_s);
    const TimeOffsetEstimate& t = result_.time_offset;
    if (t.valid && std::abs(t.offset_s) > o_.time_offset_warn_s) {
      // The filter blends the gyro into the poses, so the shift found is
      // smaller than the true offset (about half on the simulated surveys).
      result_.warnings.push_back(fmt::format(
          "the scan poses turn {:.1f} ms {} the gyro (misfit {:.2f} -> {:.2f} mrad per scan when shifted): the "
          "IMU-LiDAR time offset looks wrong, by {:+.3f} s or more; check input.lidar_time_offset_s",
          std::abs(t.offset_s) * 1e3, t.offset_s > 0 ? "after" : "before", t.rms_at_zero_rad * 1e3,
          t.rms_at_offset_rad * 1e3, t.offset_s));
    }
  }

  void RunBackEnd() {
    result_.keyframe_cloud_bytes = keyframe_clouds_.stored_bytes();
    result_.keyframe_clouds_spilled = keyframe_clouds_.spilled();
    if (keyframe_clouds_.empty()) return;
    std::vector<int64_t> stamps;
    std::vector<Eigen::Isometry3d> odometry;
    for (size_t k = 0; k < keyframe_clouds_.size(); ++k) {
      stamps.push_back(keyframe_clouds_.stamp_ns(k));
      odometry.push_back(keyframe_clouds_.world_from_body(k));
    }
    if (o_.gnss && !gnss_fixes_.empty()) {
      result_.gnss = MakeGnssObservations(gnss_fixes_, result_.front_end_trajectory, stamps, odometry, o_);
    }
    std::vector<Eigen::Isometry3d> optimised;
    BackEndResult b = OptimiseKeyframes(keyframe_clouds_, o_, /*gravity=*/!lidar_only_, &optimised,
                                        result_.gnss.has_origin ? &result_.gnss.observations : nullptr);
    result_.loops = std::move(b.loops);
    result_.loops_closed = b.loops_closed;
    result_.max_loop_correction_m = b.max_correction_m;
    result_.gnss_in_graph = b.gnss_in_graph;
    result_.georeference = b.georeference;
    if (result_.gnss.has_origin && !b.georeference.valid) {
      result_.warnings.push_back("the log's GNSS fixes do not georeference the map: " + b.georeference.why_not);
    }
    if (b.graph.poses.empty()) return;
    CorrectTrajectoryAndMap(stamps, odometry, optimised, &result_.trajectory, &result_.map);
    for (size_t k = 0; k < result_.keyframes.size(); ++k) result_.keyframes[k].world_from_body = optimised[k];
    result_.distance_m = 0;
    for (size_t i = 1; i < result_.trajectory.size(); ++i) {
      result_.distance_m += (result_.trajectory[i].world_from_body.translation() -
                             result_.trajectory[i - 1].world_from_body.translation()).norm();
    }
  }

  std::vector<GnssFix> gnss_fixes_;
  config::OdometryOptions o_;
  Eigen::Isometry3d imu_from_lidar_;
  bool lidar_only_ = false;
  bool use_labels_ = false;  // scans may carry a label field from odometry.scan_labels
  LabelVoxels label_voxels_{kLabelVoxelM};
  Eigen::Vector3d lidar_only_omega_rad_s_ = Eigen::Vector3d::Zero();
  ImuNoise noise_;
  ImuInitializer init_;
  bool initialised_ = false;
  NavState x_;
  Covariance15 p_ = Covariance15::Identity();
  Eigen::Vector3d gravity_ = Eigen::Vector3d::Zero();
  ImuSample last_imu_;
  std::deque<ImuSample> imu_;
  // Scans waiting for the IMU to pass their end (checked at every IMU sample:
  // the end is found once, not on each check).
  struct WaitingScan {
    Scan scan;
    int64_t end_ns = 0;
  };
  std::deque<WaitingScan> scans_;
  std::vector<Scan> still_scans_;
  TiledMap map_;
  CubeBudget map_budget_;
  VoxelMap output_map_;
  bool trimmed_once_ = false;
  Eigen::Vector3d last_trim_ = Eigen::Vector3d::Zero();
  std::vector<GyroSample> imu_log_;  // every IMU sample's gyro, for the time offset check
  KeyframeClouds keyframe_clouds_;
  std::vector<Eigen::Vector3d> keyframe_points_;  // the open keyframe's, in its frame
  Eigen::Isometry3d keyframe_from_world_ = Eigen::Isometry3d::Identity();
  config::OdometryOptions registration_options_;
  PendingMapUpdate pending_;
  OdometryResult result_;
};


}  // namespace

namespace {

// Gives each scan its labels from the label log, read in step (both logs are
// in stamp order): a `label` field on the scan's cloud when the log has a
// message with the scan's stamp.
class ScanLabelJoin {
 public:
  explicit ScanLabelJoin(io::SurveyReader& labels) : labels_(labels) { Advance(); }

  void Attach(Scan* scan) {
    while (have_ && next_.scan.stamp_ns < scan->stamp_ns) Advance();
    if (!have_ || next_.scan.stamp_ns != scan->stamp_ns) return;
    const std::string& path = labels_.Summary().path;
    const PointField* field = next_.scan.cloud.FindField(fields::kLabel);
    if (field == nullptr) throw Error("odometry.scan_labels: " + path + ": its scans have no \"label\" field");
    if (next_.scan.cloud.size() != scan->cloud.size()) {
      throw Error("odometry.scan_labels: " + path + ": the labels of the scan at " +
                  io::FormatStampSeconds(scan->stamp_ns) + " s have " + std::to_string(next_.scan.cloud.size()) +
                  " points, the scan " + std::to_string(scan->cloud.size()));
    }
    scan->cloud.AddField(fields::kLabel, FieldType::kUInt8) = field->values;
    Advance();
  }

 private:
  void Advance() {
    have_ = false;
    while (labels_.Next(&next_)) {
      if (next_.kind == io::LogMessage::Kind::kScan) {
        have_ = true;
        return;
      }
    }
  }

  io::SurveyReader& labels_;
  io::LogMessage next_;
  bool have_ = false;
};

// Every scan allocates and frees a few MB (its points, keys, centroids,
// neighbour lists) on both threads. With glibc's defaults, blocks from
// 128 KB up may come from mmap and freed heap tops above twice that go back
// to the system, so scans faulted their buffers in afresh (page faults are
// slow on a VM). Blocks up to 32 MB now come from the heap and stay there
// (the runner trims the heap after each stage).
void TuneAllocatorForOdometry() {
  static std::once_flag once;
  std::call_once(once, [] {
    mallopt(M_MMAP_THRESHOLD, 32 << 20);
    mallopt(M_TRIM_THRESHOLD, 256 << 20);
  });
}

}  // namespace

ScanLabeller LabelsFromLog(io::SurveyReader& labels) {
  auto join = std::make_shared<ScanLabelJoin>(labels);
  return [join](Scan* scan) { join->Attach(scan); };
}

OdometryResult RunOdometry(io::SurveyReader& reader, const config::OdometryOptions& options,
                           const Eigen::Isometry3d& imu_from_lidar, const OdometryProgress& progress,
                           const ScanLabeller& labeller, const std::string& spill_dir) {
  std::string why;
  if (!options.Check(&why)) throw Error("odometry." + why);
  TuneAllocatorForOdometry();
  const bool lidar_only = reader.Summary().imu_topic.empty();
  Odometry odometry(options, imu_from_lidar, lidar_only, static_cast<bool>(labeller), spill_dir);
  odometry.progress = progress;
  size_t labelled = 0, unlabelled = 0;
  bool any_imu = false;
  const auto started = std::chrono::steady_clock::now();
  {
    // The log is read and decoded on a thread of its own, a few scans ahead:
    // the messages come in the same order, so the result is the same, but
    // decompressing and decoding the next scans overlaps registering this one.
    io::MessagePrefetch prefetch(reader);
    io::LogMessage message;
    while (prefetch.Next(&message)) {
      any_imu = any_imu || message.kind == io::LogMessage::Kind::kImu;
      if (labeller && message.kind == io::LogMessage::Kind::kScan) {
        labeller(&message.scan);
        ++(message.scan.cloud.HasField(fields::kLabel) ? labelled : unlabelled);
      }
      odometry.Add(message);
    }
  }
  if (!lidar_only && !any_imu) {
    throw Error("odometry: " + reader.Summary().path + " names IMU topic " + reader.Summary().imu_topic +
                " but holds no IMU samples");
  }
  OdometryResult result = odometry.Finish(started);
  result.scans_labelled = labelled;
  result.scans_unlabelled = unlabelled;
  if (unlabelled > 0 && options.scan_labels_stride == 1) {
    result.warnings.push_back(std::to_string(unlabelled) + " of " + std::to_string(labelled + unlabelled) +
                              " scans had no labels (odometry.scan_labels): those were registered with all their points");
  }
  if (lidar_only) {
    result.warnings.insert(result.warnings.begin(),
                           "the log has no IMU: LiDAR-only odometry with a constant-velocity prediction; the map "
                           "frame is the first scan's body frame (not levelled)");
  }
  if (result.trajectory.empty()) {
    // A LiDAR on another clock is the usual cause; the reader has said so.
    std::string cause;
    for (const auto& w : reader.Summary().warnings) {
      if (w.find("input.lidar_time_offset_s") != std::string::npos) cause = "; " + w;
    }
    throw Error("odometry: " + reader.Summary().path + ": no scan after the IMU initialisation (" +
                std::to_string(result.scans_before_init) + " scans before it)" + cause);
  }
  return result;
}

}  // namespace forestinv::odometry
