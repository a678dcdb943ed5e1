#pragma once
// Trajectory accuracy against ground truth, as evo and the KITTI benchmark
// report it:
// - ATE: estimate poses associated with truth by time (truth interpolated),
//   the estimate aligned to the truth by Umeyama's least-squares similarity
//   (SE(3), or Sim(3) with scale), then statistics of the position error.
// - RPE per metre: over every truth stretch of a given path length, the error
//   of the estimate's relative motion, as a share of the distance travelled
//   (translation, %) and as an angle per 100 m (rotation).
#include <Eigen/Geometry>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

namespace forestinv::eval {

struct TimedPose {
  int64_t stamp_ns = 0;
  Eigen::Isometry3d world_from_body = Eigen::Isometry3d::Identity();
};

struct TrajectoryEvalOptions {
  // Truth poses bracketing an estimate stamp may be at most this far apart;
  // estimates in longer truth gaps or outside the truth's time span are dropped.
  int64_t max_time_gap_ns = 100'000'000;
  bool align = true;            // Umeyama alignment before ATE (off: frames already shared)
  bool align_scale = false;     // Sim(3) instead of SE(3) (monocular-style estimates)
  double rpe_segment_m = 10.0;  // path length of one RPE stretch
  bool Check(std::string* why) const;
};

// evo's statistics; NaN when empty. stddev is the population standard deviation (numpy.std, as evo).
struct ErrorStats {
  size_t count = 0;
  double rmse = std::numeric_limits<double>::quiet_NaN();
  double mean = std::numeric_limits<double>::quiet_NaN();
  double median = std::numeric_limits<double>::quiet_NaN();
  double stddev = std::numeric_limits<double>::quiet_NaN();
  double min = std::numeric_limits<double>::quiet_NaN();
  double max = std::numeric_limits<double>::quiet_NaN();
};
ErrorStats ComputeErrorStats(std::vector<double> errors);

struct AssociatedPose {
  int64_t stamp_ns = 0;
  Eigen::Isometry3d estimate = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d truth = Eigen::Isometry3d::Identity();  // interpolated at stamp_ns
};

// Pairs every estimate pose with the truth at its stamp: position linear, rotation
// slerp between the bracketing truth poses. Both inputs are sorted by stamp
// here; a duplicated truth stamp keeps the first pose.
std::vector<AssociatedPose> AssociateByTime(const std::vector<TimedPose>& estimate,
                                            const std::vector<TimedPose>& truth, int64_t max_time_gap_ns);

struct Similarity {
  double scale = 1.0;
  Eigen::Isometry3d truth_from_estimate = Eigen::Isometry3d::Identity();  // rotation and translation
  Eigen::Vector3d Apply(const Eigen::Vector3d& p) const { return truth_from_estimate * (scale * p); }
};
// Umeyama (1991): the similarity minimising Σ |truth_i − (s·R·estimate_i + t)|².
// Throws Error when fewer than 3 points or the points are (nearly) collinear
// and the rotation is not determined.
Similarity AlignUmeyama(const std::vector<Eigen::Vector3d>& estimate_points,
                        const std::vector<Eigen::Vector3d>& truth_points, bool with_scale);

struct TrajectoryMetrics {
  size_t num_estimate_poses = 0, num_truth_poses = 0, num_associated = 0;
  Similarity alignment;
  ErrorStats ate_translation_m;  // |truth − aligned estimate| per associated pose
  ErrorStats ate_rotation_deg;   // angle of truth⁻¹ · aligned estimate
  double path_length_m = 0;      // along the associated truth poses
  size_t rpe_segments = 0;       // stretches of rpe_segment_m found
  double rpe_translation_pct = std::numeric_limits<double>::quiet_NaN();        // mean
  double rpe_rotation_deg_per_100m = std::numeric_limits<double>::quiet_NaN();  // mean
  ErrorStats rpe_translation_m;  // per-stretch relative translation error
};

// Throws Error when the options fail Check or fewer than 3 poses associate.
TrajectoryMetrics EvaluateTrajectory(const std::vector<TimedPose>& estimate,
                                     const std::vector<TimedPose>& truth,
                                     const TrajectoryEvalOptions& options = {});

}  // namespace forestinv::eval
