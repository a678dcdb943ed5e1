#pragma once
// The simulated survey: every beam of every frame cast from the LiDAR pose at
// the beam's own firing time, so the frames carry real motion distortion, and
// reported — as a real sensor does — in the LiDAR frame at that same time.
//
// Timing: frame k starts at k / frame_rate_hz on the trajectory's clock
// (t = 0 is the trajectory start); a survey holds the frames that end within
// the trajectory. Stamps are true times: whoever writes them out applies
// sensor.lidar_time_offset_s.
//
// Determinism: each beam's noise comes from BeamRandom(seed, frame, beam),
// beams are traced in parallel into fixed slots and compacted in beam order,
// so the output is byte-identical for any number of TBB threads.
#include <Eigen/Core>
#include <cstdint>
#include <functional>
#include <vector>

#include "forestinv/config/sim_sensor_options.hpp"
#include "forestinv/core/semantic_class.hpp"
#include "forestinv/sim/beam_return.hpp"
#include "forestinv/sim/ground_truth.hpp"
#include "forestinv/sim/lidar_model.hpp"
#include "forestinv/sim/ray_caster.hpp"
#include "forestinv/sim/scene_geometry.hpp"
#include "forestinv/sim/trajectory.hpp"

namespace forestinv::sim {

struct SimPoint {
  Eigen::Vector3f xyz_lidar_m;  // in the LiDAR frame at the point's own time
  float intensity;              // 0..255, Livox reflectivity scale
  int64_t time_offset_ns;       // from the frame start
  uint16_t ring;
  uint8_t tag;  // kTagNormal, or kTagMixedEdge for a merged edge echo
  SemanticClass semantic_class;
  int32_t tree_id;  // -1 when the surface belongs to no tree
};

struct SimFrame {
  int64_t frame_index = 0;
  double start_time_s = 0;       // trajectory clock
  std::vector<SimPoint> points;  // in firing order
};

struct SurveyStats {
  int64_t num_frames = 0;
  int64_t num_beams = 0;
  int64_t num_points = 0;
  int64_t num_dropouts = 0;      // beams lost to sensor.dropout_probability
  int64_t num_mixed_points = 0;  // merged edge echoes (tag kTagMixedEdge)
};

// Frames whose whole span [k, k + 1) / frame_rate lies within the trajectory.
int64_t NumSurveyFrames(const Trajectory& trajectory, const LidarModel& model);

// Wind in the foliage: each return from a foliage surface is moved by where
// the wind has blown that part of the crown at the beam's time. Crowns sway
// as a whole (each tree with its own phase, period_s), leaves and twigs
// flutter about three times faster in patches about a metre across. Along
// each horizontal axis the sway reaches 0.75 × sway_m and the flutter 0.35 ×
// sway_m (half that vertically); 0: still air. Stems, ground and
// understory other than foliage stay put. The geometry itself does not move
// (occlusion is the still forest's): enough to give registration a moving
// part of the scene, which is what the odometry's semantic feedback is for.
struct Wind {
  double sway_m = 0;
  double period_s = 4.0;
};

// The displacement Wind gives a foliage return at world point p of tree
// tree_id (-1: understory) at time t_s.
Eigen::Vector3f WindOffset(const Wind& wind, const Eigen::Vector3f& p, int32_t tree_id, double t_s);

// One frame. Trajectory::StateAt must be safe to call from several threads
// (it is const). Throws Error naming sensor.* for options that fail Check().
SimFrame SimulateFrame(const RayCaster& caster, const SceneGeometry& geometry,
                       const Trajectory& trajectory, const LidarModel& model,
                       const config::SensorOptions& sensor, uint64_t seed, int64_t frame_index,
                       const Wind& wind = {});

// Every frame of the survey, handed to on_frame in order. When `trees` is not
// null, fills each tree's visible_fraction: the share of the 36 10° sectors
// around breast_height_centre_m (seen from above) holding at least one
// ordinary (not merged-edge) trunk return of that tree within ±0.1 m of
// breast height, over the whole survey.
SurveyStats SimulateScans(const RayCaster& caster, const SceneGeometry& geometry,
                          const Trajectory& trajectory, const LidarModel& model,
                          const config::SensorOptions& sensor, uint64_t seed,
                          std::vector<TreeTruth>* trees,
                          const std::function<void(const SimFrame&)>& on_frame, const Wind& wind = {});

}  // namespace forestinv::sim
