#include "forestinv/trees/stem_axis_fit.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>

#include "forestinv/trees/circle_fit.hpp"

namespace forestinv::trees {

namespace {

constexpr double kPi = 3.14159265358979323846;
// Slice centres farther than this from the line through the others are a
// branch, a neighbour or a bad partial-arc fit, not the stem's axis: sweep
// bends a stem by millimetres over the axis slices' two metres.
constexpr double kMaxCentreOffsetM = 0.03;
// The first pass slices horizontally; the second perpendicular to the first
// line. A third changes the direction by far less than its noise.
constexpr int kAxisPasses = 2;
// Ground samples spread over less than this (RMS distance from their mean)
// cannot tell a slope from DEM noise.
constexpr double kMinGroundSpreadM = 0.05;

struct SliceCentre {
  double s_m;
  Eigen::Vector2d ab;  // slice coordinates of the circle centre
};

// c(s) = α + β·s through the centres, least squares in each coordinate.
bool FitCentreLine(const std::vector<SliceCentre>& centres, Eigen::Vector2d* alpha, Eigen::Vector2d* beta) {
  if (centres.size() < 2) return false;
  double ms = 0;
  Eigen::Vector2d mc = Eigen::Vector2d::Zero();
  for (const auto& c : centres) {
    ms += c.s_m;
    mc += c.ab;
  }
  ms /= static_cast<double>(centres.size());
  mc /= static_cast<double>(centres.size());
  double sss = 0;
  Eigen::Vector2d ssc = Eigen::Vector2d::Zero();
  for (const auto& c : centres) {
    sss += (c.s_m - ms) * (c.s_m - ms);
    ssc += (c.s_m - ms) * (c.ab - mc);
  }
  if (!(sss > 1e-6)) return false;  // all at one height: no direction
  *beta = ssc / sss;
  *alpha = mc - *beta * ms;
  return true;
}

}  // namespace

uint64_t MixSeed(uint64_t seed, uint64_t value) {
  // The SplitMix64 finaliser is a bijection of 64-bit words: finalise the
  // seed, fold the value in, finalise again. For one seed, distinct values
  // can never collide.
  const auto finalise = [](uint64_t z) {
    z += 0x9E3779B97F4A7C15ull;
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
  };
  return finalise(finalise(seed) ^ value);
}

GroundPlane FitGroundPlane(const std::vector<Eigen::Vector3d>& ground_samples_m) {
  GroundPlane plane;
  const size_t n = ground_samples_m.size();
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  for (const auto& g : ground_samples_m) mean += g.head<2>();
  mean /= static_cast<double>(n);
  plane.origin_xy = mean;
  std::vector<double> z;
  z.reserve(n);
  Eigen::Matrix2d cov = Eigen::Matrix2d::Zero();
  for (const auto& g : ground_samples_m) {
    z.push_back(g.z());
    const Eigen::Vector2d d = g.head<2>() - mean;
    cov.noalias() += d * d.transpose();
  }
  cov /= static_cast<double>(n);
  std::nth_element(z.begin(), z.begin() + static_cast<std::ptrdiff_t>(n / 2), z.end());
  plane.z0_m = z[n / 2];
  // A slope needs spread in both directions (a thin arc of stem points is a line on the ground).
  const double min_var = Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d>(cov).eigenvalues()(0);
  if (n < 3 || !(min_var > kMinGroundSpreadM * kMinGroundSpreadM)) return plane;
  Eigen::Vector3d rhs = Eigen::Vector3d::Zero();
  Eigen::Matrix3d normal = Eigen::Matrix3d::Zero();
  for (const auto& g : ground_samples_m) {
    const Eigen::Vector3d row(1.0, g.x() - mean.x(), g.y() - mean.y());
    normal.noalias() += row * row.transpose();
    rhs += row * g.z();
  }
  const Eigen::Vector3d abc = normal.ldlt().solve(rhs);
  if (!abc.allFinite()) return plane;
  plane.z0_m = abc(0);
  plane.slope = abc.tail<2>();
  return plane;
}

StemAxisLine StemAxisLine::Through(const Eigen::Vector3d& base_m, const Eigen::Vector3d& direction) {
  StemAxisLine line;
  line.base_m = base_m;
  line.direction = direction.normalized();
  if (line.direction.z() < 0) line.direction = -line.direction;
  // u: world x with its component along the axis removed (a stem is never
  // close to horizontal, so this never degenerates).
  line.u = (Eigen::Vector3d::UnitX() - line.direction.x() * line.direction).normalized();
  line.v = line.direction.cross(line.u);
  return line;
}

double StemAxisLine::LeanDeg() const { return std::acos(std::min(1.0, direction.z())) * 180.0 / kPi; }

StemAxisLine StemAxisLine::OnGround(const GroundPlane& ground) const {
  // Solve (base + t·d).z = ground z at (base + t·d).xy; linear, as the ground is a plane.
  const double denom = direction.z() - ground.slope.dot(direction.head<2>());
  const double t = (ground.ZAt(base_m.head<2>()) - base_m.z()) / denom;
  return Through(base_m + t * direction, direction);
}

std::vector<Eigen::Vector2d> CutSlice(const std::vector<Eigen::Vector3d>& points_m, const StemAxisLine& axis,
                                      double s_m, double thickness_m) {
  std::vector<Eigen::Vector2d> out;
  const Eigen::Vector3d centre = axis.PointAt(s_m);
  const double half = 0.5 * thickness_m;
  for (const auto& p : points_m) {
    const Eigen::Vector3d d = p - centre;
    if (std::abs(d.dot(axis.direction)) > half) continue;
    out.emplace_back(d.dot(axis.u), d.dot(axis.v));
  }
  return out;
}

AxisFit EstimateStemAxis(const std::vector<Eigen::Vector3d>& points_m, const GroundPlane& ground,
                         const config::FitDbhOptions& options, uint64_t seed) {
  AxisFit fit;
  // Start vertical through the points' mean position.
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const auto& p : points_m) mean += p;
  if (!points_m.empty()) mean /= static_cast<double>(points_m.size());
  fit.axis = StemAxisLine::Through(mean, Eigen::Vector3d::UnitZ()).OnGround(ground);
  const int num_slices =
      static_cast<int>(
          std::floor((options.axis_max_height_m - options.axis_min_height_m) / options.axis_step_m + 1e-9)) +
      1;
  for (int pass = 0; pass < kAxisPasses; ++pass) {
    std::vector<SliceCentre> centres;
    for (int k = 0; k < num_slices; ++k) {
      const double s = options.axis_min_height_m + k * options.axis_step_m;
      const std::vector<Eigen::Vector2d> slice = CutSlice(points_m, fit.axis, s, options.slice_thickness_m);
      const CircleFit circle =
          FitCircleAlgebraicRobust(slice, options, MixSeed(seed, static_cast<uint64_t>(pass * 1000 + k)));
      if (circle.converged) centres.push_back({s, circle.centre_m});
    }
    Eigen::Vector2d alpha, beta;
    bool have_line = FitCentreLine(centres, &alpha, &beta);
    // Drop the worst centre while it is off the line and three would remain.
    while (have_line && centres.size() > 3) {
      size_t worst = 0;
      double worst_d = -1;
      for (size_t i = 0; i < centres.size(); ++i) {
        const double d = (centres[i].ab - (alpha + beta * centres[i].s_m)).norm();
        if (d > worst_d) {
          worst_d = d;
          worst = i;
        }
      }
      if (worst_d <= kMaxCentreOffsetM) break;
      centres.erase(centres.begin() + static_cast<std::ptrdiff_t>(worst));
      have_line = FitCentreLine(centres, &alpha, &beta);
    }
    fit.slices_used = static_cast<int>(centres.size());
    if (!have_line) {
      fit.valid = false;
      fit.reason =
          std::to_string(centres.size()) + " axis slice(s) with a circle; need two at different heights";
      // Keep the vertical axis, through the one centre there is when there is one.
      if (centres.size() == 1) {
        fit.axis =
            StemAxisLine::Through(fit.axis.FromSlice(centres[0].s_m, centres[0].ab), fit.axis.direction)
                .OnGround(ground);
      }
      return fit;
    }
    const StemAxisLine next =
        StemAxisLine::Through(fit.axis.FromSlice(0, alpha),
                              fit.axis.direction + beta.x() * fit.axis.u + beta.y() * fit.axis.v)
            .OnGround(ground);
    if (next.LeanDeg() > options.max_lean_deg) {
      fit.valid = false;
      fit.reason = "axis through the slice centres leans " + std::to_string(next.LeanDeg()) +
                   " deg (max_lean_deg " + std::to_string(options.max_lean_deg) + ")";
      fit.axis =
          StemAxisLine::Through(fit.axis.FromSlice(0, alpha), Eigen::Vector3d::UnitZ()).OnGround(ground);
      return fit;
    }
    fit.axis = next;
    fit.valid = true;
  }
  return fit;
}

}  // namespace forestinv::trees
