#include "forestinv/sim/survey_sim.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <bitset>
#include <cmath>
#include <unordered_map>

#include "forestinv/core/error.hpp"
#include "forestinv/core/xyz_qxyzw.hpp"

namespace forestinv::sim {

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr int kNumVisibilitySectors = 36;  // 10° each
constexpr double kBreastHeightHalfWindowM = 0.1;
// Beams per TBB task: enough to amortise scheduling, small enough that a
// frame of ~20 k beams spreads over many cores.
constexpr size_t kBeamGrain = 256;

// One traced beam, kept in its beam's slot until the frame is compacted.
struct Slot {
  bool valid = false;
  bool dropped = false;
  SimPoint point{};
  Eigen::Vector3f xyz_world_m = Eigen::Vector3f::Zero();  // for the visibility bookkeeping
};

BeamPhysics PhysicsOf(const config::SensorOptions& sensor) {
  BeamPhysics physics;
  physics.min_range_m = static_cast<float>(sensor.min_range_m);
  physics.max_range_m = static_cast<float>(sensor.max_range_m);
  physics.range_noise_m = static_cast<float>(sensor.range_noise_m);
  physics.dropout_probability = static_cast<float>(sensor.dropout_probability);
  physics.beam_divergence_rad = static_cast<float>(sensor.beam_divergence_mrad * 1e-3);
  return physics;
}

void CheckSensor(const config::SensorOptions& sensor) {
  std::string why;
  if (!sensor.Check(&why)) throw Error("sensor." + why);
}

// A phase in [0, 2π) from a hash of n and which (splitmix64's finaliser).
double PhaseOf(uint64_t n, uint64_t which) {
  uint64_t z = n * 0x9E3779B97F4A7C15ull + which * 0xBF58476D1CE4E5B9ull + 0x94D049BB133111EBull;
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  z ^= z >> 31;
  return 2.0 * kPi * static_cast<double>(z >> 11) / static_cast<double>(uint64_t{1} << 53);
}

// Traces every beam of one frame into `slots` (resized to the beam count).
void TraceFrame(const RayCaster& caster, const SceneGeometry& geometry,
                const Trajectory& trajectory, const LidarModel& model,
                const config::SensorOptions& sensor, uint64_t seed, int64_t frame_index,
                const Wind& wind, std::vector<Slot>* slots) {
  const std::vector<Beam> beams = model.FrameBeams(frame_index);
  const double frame_period_s = 1.0 / model.FrameRateHz();
  const double start_s = static_cast<double>(frame_index) * frame_period_s;
  const auto last_offset_ns = static_cast<int64_t>(std::ceil(frame_period_s * 1e9)) - 1;
  const Eigen::Isometry3d imu_from_lidar = IsometryFromXyzQxyzw(sensor.imu_from_lidar_xyz_qxyzw);
  const BeamPhysics physics = PhysicsOf(sensor);
  const double duration_s = trajectory.DurationS();
  slots->assign(beams.size(), Slot{});

  tbb::parallel_for(
      tbb::blocked_range<size_t>(0, beams.size(), kBeamGrain),
      [&](const tbb::blocked_range<size_t>& range) {
        // Beams fired together (an Ouster column) share one trajectory lookup.
        double pose_time_s = -1;
        Eigen::Isometry3d world_from_lidar = Eigen::Isometry3d::Identity();
        for (size_t i = range.begin(); i != range.end(); ++i) {
          const Beam& beam = beams[i];
          // Clamped: the last frame may end a rounding error past the trajectory.
          const double t_s = std::min(start_s + beam.time_offset_s, duration_s);
          if (t_s != pose_time_s) {
            world_from_lidar = trajectory.StateAt(t_s).world_from_body * imu_from_lidar;
            pose_time_s = t_s;
          }
          const Eigen::Vector3f direction_lidar = BeamDirection(beam);
          const Eigen::Vector3f origin_world = world_from_lidar.translation().cast<float>();
          const Eigen::Vector3f direction_world =
              (world_from_lidar.linear() * direction_lidar.cast<double>())
                  .normalized()
                  .cast<float>();
          const BeamReturn echo =
              TraceBeam(caster, geometry, origin_world, direction_world, physics,
                        BeamRandom(seed, frame_index, static_cast<int64_t>(i)));
          Slot& slot = (*slots)[i];
          slot.dropped = echo.dropped;
          if (!echo.valid) continue;
          const SurfaceTag& surface = geometry.tags[echo.surface];
          slot.valid = true;
          slot.point.xyz_lidar_m = echo.range_m * direction_lidar;
          slot.point.intensity = echo.intensity;
          slot.point.time_offset_ns = std::min(
              static_cast<int64_t>(std::llround(beam.time_offset_s * 1e9)), last_offset_ns);
          slot.point.ring = beam.ring;
          slot.point.tag = echo.tag;
          slot.point.semantic_class = surface.semantic_class;
          slot.point.tree_id = surface.tree_id;
          slot.xyz_world_m =
              (world_from_lidar * slot.point.xyz_lidar_m.cast<double>()).cast<float>();
          if (wind.sway_m > 0 && surface.semantic_class == SemanticClass::kFoliage) {
            slot.xyz_world_m += WindOffset(wind, slot.xyz_world_m, surface.tree_id, t_s);
            slot.point.xyz_lidar_m = (world_from_lidar.inverse() * slot.xyz_world_m.cast<double>()).cast<float>();
          }
        }
      });
}

SimFrame Compact(const std::vector<Slot>& slots, int64_t frame_index, double frame_period_s) {
  SimFrame frame;
  frame.frame_index = frame_index;
  frame.start_time_s = static_cast<double>(frame_index) * frame_period_s;
  size_t n = 0;
  for (const Slot& s : slots) n += s.valid ? 1 : 0;
  frame.points.reserve(n);
  for (const Slot& s : slots) {
    if (s.valid) frame.points.push_back(s.point);
  }
  return frame;
}

// Which 10° sectors round each tree's breast-height centre have been seen.
class VisibilityTally {
 public:
  explicit VisibilityTally(const std::vector<TreeTruth>& trees) : trees_(trees) {
    for (size_t i = 0; i < trees.size(); ++i) index_of_tree_[trees[i].tree_id] = i;
    seen_.resize(trees.size());
  }

  void Add(const Slot& slot) {
    const SimPoint& p = slot.point;
    if (!slot.valid || p.semantic_class != SemanticClass::kTrunk || p.tag != kTagNormal) return;
    const auto it = index_of_tree_.find(p.tree_id);
    if (it == index_of_tree_.end()) return;
    const Eigen::Vector3d d =
        slot.xyz_world_m.cast<double>() - trees_[it->second].breast_height_centre_m;
    if (std::abs(d.z()) > kBreastHeightHalfWindowM) return;
    const double turns = (std::atan2(d.y(), d.x()) + kPi) / (2 * kPi);  // [0, 1]
    const int sector =
        std::min(static_cast<int>(turns * kNumVisibilitySectors), kNumVisibilitySectors - 1);
    seen_[it->second].set(static_cast<size_t>(sector));
  }

  void Store(std::vector<TreeTruth>* trees) const {
    for (size_t i = 0; i < trees->size(); ++i) {
      (*trees)[i].visible_fraction = static_cast<double>(seen_[i].count()) / kNumVisibilitySectors;
    }
  }

 private:
  const std::vector<TreeTruth>& trees_;
  std::unordered_map<int32_t, size_t> index_of_tree_;
  std::vector<std::bitset<kNumVisibilitySectors>> seen_;
};

}  // namespace

Eigen::Vector3f WindOffset(const Wind& wind, const Eigen::Vector3f& p, int32_t tree_id, double t_s) {
  // Understory foliage (no tree) sways in 2 m patches.
  const uint64_t who = tree_id >= 0 ? static_cast<uint64_t>(tree_id)
                                    : (uint64_t{1} << 40) ^ (static_cast<uint64_t>(static_cast<int64_t>(std::floor(p.x() / 2.0))) << 20) ^
                                          static_cast<uint64_t>(static_cast<int64_t>(std::floor(p.y() / 2.0)) & 0xFFFFF);
  const double w = 2.0 * kPi / wind.period_s;
  const double k = 2.0 * kPi;  // per metre: patches about a metre across
  const Eigen::Vector3d sway(std::sin(w * t_s + PhaseOf(who, 1)), std::sin(1.17 * w * t_s + PhaseOf(who, 2)), 0.0);
  const Eigen::Vector3d flutter(std::sin(3.1 * w * t_s + k * (p.x() + p.z()) + PhaseOf(who, 3)),
                                std::sin(2.7 * w * t_s + k * (p.y() - p.z()) + PhaseOf(who, 4)),
                                0.5 * std::sin(3.7 * w * t_s + k * (p.x() + p.y()) + PhaseOf(who, 5)));
  return (wind.sway_m * (0.75 * sway + 0.35 * flutter)).cast<float>();
}

int64_t NumSurveyFrames(const Trajectory& trajectory, const LidarModel& model) {
  const double period_s = 1.0 / model.FrameRateHz();
  const double duration_s = trajectory.DurationS();
  if (!(duration_s > 0)) return 0;
  // 0.3 s / 0.1 s is 2.9999999999999996 in doubles: a frame ending within
  // a nanosecond of the end still counts (its beams fire strictly before).
  auto n = static_cast<int64_t>(std::floor(duration_s / period_s + 1e-9));
  while (n > 0 && static_cast<double>(n) * period_s > duration_s + 1e-9) --n;
  return n;
}

SimFrame SimulateFrame(const RayCaster& caster, const SceneGeometry& geometry,
                       const Trajectory& trajectory, const LidarModel& model,
                       const config::SensorOptions& sensor, uint64_t seed, int64_t frame_index,
                       const Wind& wind) {
  CheckSensor(sensor);
  std::vector<Slot> slots;
  TraceFrame(caster, geometry, trajectory, model, sensor, seed, frame_index, wind, &slots);
  return Compact(slots, frame_index, 1.0 / model.FrameRateHz());
}

SurveyStats SimulateScans(const RayCaster& caster, const SceneGeometry& geometry,
                          const Trajectory& trajectory, const LidarModel& model,
                          const config::SensorOptions& sensor, uint64_t seed,
                          std::vector<TreeTruth>* trees,
                          const std::function<void(const SimFrame&)>& on_frame, const Wind& wind) {
  CheckSensor(sensor);
  SurveyStats stats;
  const std::vector<TreeTruth> no_trees;
  VisibilityTally tally(trees != nullptr ? *trees : no_trees);
  const int64_t num_frames = NumSurveyFrames(trajectory, model);
  std::vector<Slot> slots;
  for (int64_t k = 0; k < num_frames; ++k) {
    TraceFrame(caster, geometry, trajectory, model, sensor, seed, k, wind, &slots);
    for (const Slot& s : slots) {
      tally.Add(s);
      stats.num_dropouts += s.dropped ? 1 : 0;
      stats.num_mixed_points += (s.valid && s.point.tag == kTagMixedEdge) ? 1 : 0;
    }
    const SimFrame frame = Compact(slots, k, 1.0 / model.FrameRateHz());
    ++stats.num_frames;
    stats.num_beams += static_cast<int64_t>(slots.size());
    stats.num_points += static_cast<int64_t>(frame.points.size());
    if (on_frame) on_frame(frame);
  }
  if (trees != nullptr) tally.Store(trees);
  return stats;
}

}  // namespace forestinv::sim
