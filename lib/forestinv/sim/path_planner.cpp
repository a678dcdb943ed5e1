#include "forestinv/sim/path_planner.hpp"

#include <algorithm>
#include <cmath>

#include "forestinv/core/error.hpp"
#include "forestinv/sim/sequence_filter.hpp"

namespace forestinv::sim {

namespace {

using Eigen::Vector2d;

constexpr double kLoopTurnRadiusM = 3.0;
constexpr double kLaneSpacingTargetM = 6.5;  // lanes end up 5–8 m apart
constexpr double kTransectOvershootM = 5.0;  // beyond each plot edge
constexpr double kTransectTurnRadiusM = 20.0;
constexpr double kTransectSwayFraction = 0.1;  // of the half width, for the S-curve
constexpr double kMinTurnRadiusM = 0.5;
constexpr double kDenseSpacingM = 0.05;
constexpr double kSmoothingSigmaM = 1.0;
constexpr double kKnotSpacingM = 0.2;

// Corner points of a polyline and the fillet radius wanted at its turns.
struct Corners {
  std::vector<Vector2d> points;
  bool closed = false;
  double radius_m = 0;
};

// Figure-eight of two rounded rectangles: from the centre up to the top
// edge, along it to the +x corner, down the +x side, along the bottom edge
// and diagonally back through the centre; then the same on the −x side. The
// turns are 90° at the plot corners and ~60° where the diagonals meet the
// edges (sharper turns would cut the corners by r·(1/cos(turn/2) − 1)).
// The centre is listed once (a straight pass, zero turn); the second pass
// through it is the diagonal from (+a/2, −b) to (−a/2, +b).
Corners LoopCorners(double a, double b) {
  const double m = 0.5 * a;
  return {{{0, 0}, {m, b}, {a, b}, {a, -b}, {m, -b}, {-m, b}, {-a, b}, {-a, -b}, {-m, -b}},
          true,
          kLoopTurnRadiusM};
}

// Lanes along the first coordinate; `swap` maps them to world y.
Corners LawnmowerCorners(double a_long, double b_short, bool swap) {
  const int lanes =
      std::max(2, static_cast<int>(std::lround(2 * b_short / kLaneSpacingTargetM)) + 1);
  const double spacing = 2 * b_short / (lanes - 1);
  Corners c;
  for (int j = 0; j < lanes; ++j) {
    const double y = -b_short + j * spacing;
    const double x0 = (j % 2 == 0) ? -a_long : a_long;
    c.points.emplace_back(x0, y);
    c.points.emplace_back(-x0, y);
  }
  if (swap) {
    for (Vector2d& p : c.points) p = Vector2d(p.y(), p.x());
  }
  c.radius_m = kLoopTurnRadiusM;
  return c;
}

Corners TransectCorners(double half_long, double b_short, bool swap) {
  const double end = half_long + kTransectOvershootM;
  const double sway = kTransectSwayFraction * b_short;
  Corners c{{{-end, -sway}, {-half_long / 3, sway}, {half_long / 3, -sway}, {end, sway}},
            false,
            kTransectTurnRadiusM};
  if (swap) {
    for (Vector2d& p : c.points) p = Vector2d(p.y(), p.x());
  }
  return c;
}

// One line or circular arc of the filleted polyline.
struct Piece {
  Vector2d start = Vector2d::Zero();
  Vector2d end = Vector2d::Zero();     // lines
  Vector2d centre = Vector2d::Zero();  // arcs
  double radius_m = 0;                 // 0 for a line
  double start_angle_rad = 0, sweep_rad = 0;
  double LengthM() const {
    return radius_m > 0 ? radius_m * std::abs(sweep_rad) : (end - start).norm();
  }
  Vector2d At(double l_m) const {
    if (radius_m == 0) return start + (end - start) * (l_m / std::max(LengthM(), 1e-300));
    const double angle = start_angle_rad + std::copysign(l_m / radius_m, sweep_rad);
    return centre + radius_m * Vector2d(std::cos(angle), std::sin(angle));
  }
};

double Cross(const Vector2d& a, const Vector2d& b) { return a.x() * b.y() - a.y() * b.x(); }

// Replaces each interior corner by a circular arc tangent to both of its
// segments; the radius is the wanted one or the largest that fits every
// segment (the two tangent lengths r·tan(|turn|/2) must not overlap).
std::vector<Piece> Fillet(const Corners& corners) {
  const std::vector<Vector2d>& c = corners.points;
  const size_t m = c.size();
  const size_t segments = corners.closed ? m : m - 1;
  std::vector<double> turn(m, 0.0), tan_half(m, 0.0);
  for (size_t i = 0; i < m; ++i) {
    if (!corners.closed && (i == 0 || i + 1 == m)) continue;
    const Vector2d d_in = (c[i] - c[(i + m - 1) % m]).normalized();
    const Vector2d d_out = (c[(i + 1) % m] - c[i]).normalized();
    turn[i] = std::atan2(Cross(d_in, d_out), d_in.dot(d_out));
    tan_half[i] = std::tan(0.5 * std::abs(turn[i]));
  }
  double radius = corners.radius_m;
  for (size_t i = 0; i < segments; ++i) {
    const size_t j = (i + 1) % m;
    const double factors = tan_half[i] + tan_half[j];
    if (factors > 0) radius = std::min(radius, 0.98 * (c[j] - c[i]).norm() / factors);
  }
  if (radius < kMinTurnRadiusM) {
    throw Error(
        "platform.path_inset_m: the plot minus the inset is too small for the path's turns");
  }
  std::vector<Vector2d> tangent_in(c), tangent_out(c);
  for (size_t i = 0; i < m; ++i) {
    if (tan_half[i] == 0) continue;
    const Vector2d d_in = (c[i] - c[(i + m - 1) % m]).normalized();
    const Vector2d d_out = (c[(i + 1) % m] - c[i]).normalized();
    tangent_in[i] = c[i] - d_in * radius * tan_half[i];
    tangent_out[i] = c[i] + d_out * radius * tan_half[i];
  }
  auto arc_at = [&](size_t i) {
    const Vector2d d_in = (c[i] - c[(i + m - 1) % m]).normalized();
    const Vector2d left(-d_in.y(), d_in.x());
    Piece p;
    p.radius_m = radius;
    p.centre = tangent_in[i] + left * (turn[i] > 0 ? radius : -radius);
    const Vector2d from_centre = tangent_in[i] - p.centre;
    p.start_angle_rad = std::atan2(from_centre.y(), from_centre.x());
    p.sweep_rad = turn[i];
    return p;
  };
  // Starts at corner 0 (an end point, or a zero-turn corner of a loop).
  std::vector<Piece> pieces;
  for (size_t i = 0; i < segments; ++i) {
    const size_t j = (i + 1) % m;
    Piece line;
    line.start = tangent_out[i];
    line.end = tangent_in[j];
    pieces.push_back(line);
    if (tan_half[j] > 0) pieces.push_back(arc_at(j));
  }
  return pieces;
}

// Samples at equal arc-length steps; closed: one period without the repeated
// start, open: both ends. Returns the step used.
double SampleUniform(const std::vector<Piece>& pieces, bool closed, double spacing_m,
                     std::vector<Vector2d>* points) {
  double total = 0;
  for (const Piece& p : pieces) total += p.LengthM();
  const long n = std::max(closed ? 3L : 1L, std::lround(total / spacing_m));
  const double step = total / static_cast<double>(n);
  points->clear();
  size_t piece = 0;
  double piece_start = 0;
  for (long k = 0; k < (closed ? n : n + 1); ++k) {
    const double l = std::min(total, k * step);
    while (piece + 1 < pieces.size() && l > piece_start + pieces[piece].LengthM()) {
      piece_start += pieces[piece].LengthM();
      ++piece;
    }
    points->push_back(pieces[piece].At(std::min(l - piece_start, pieces[piece].LengthM())));
  }
  return step;
}

// 5-point Gauss–Legendre arc length of a spline between parameters u0 and u1.
double ArcLength(const UniformCubicSpline<2>& spline, double u0, double u1) {
  static const double kNodes[5] = {-0.9061798459386640, -0.5384693101056831, 0.0,
                                   0.5384693101056831, 0.9061798459386640};
  static const double kWeights[5] = {0.2369268850561891, 0.4786286704993665, 0.5688888888888889,
                                     0.4786286704993665, 0.2369268850561891};
  const double mid = 0.5 * (u0 + u1), half = 0.5 * (u1 - u0);
  double sum = 0;
  for (int k = 0; k < 5; ++k)
    sum += kWeights[k] * spline.Evaluate(mid + half * kNodes[k]).d1.norm();
  return sum * half;
}

// Re-knots `curve` at equal arc-length steps of ~knot_spacing_m, so that the
// new spline's parameter is arc length (Newton on s(u) inside each interval).
UniformCubicSpline<2> ReparameteriseByArcLength(const UniformCubicSpline<2>& curve,
                                                double knot_spacing_m) {
  const double h = curve.Spacing();
  const size_t intervals = static_cast<size_t>(std::lround(curve.Length() / h));
  std::vector<double> cumulative(intervals + 1, 0.0);
  for (size_t k = 0; k < intervals; ++k) {
    cumulative[k + 1] = cumulative[k] + ArcLength(curve, k * h, (k + 1) * h);
  }
  const double total = cumulative.back();
  const bool closed = curve.Closed();
  const long n = std::max(closed ? 3L : 1L, std::lround(total / knot_spacing_m));
  const double step = total / static_cast<double>(n);
  std::vector<Vector2d> knots;
  size_t k = 0;
  for (long j = 0; j < (closed ? n : n + 1); ++j) {
    const double s = std::min(total, j * step);
    while (k + 1 < intervals && s > cumulative[k + 1]) ++k;
    const double u0 = k * h;
    const double length_k = cumulative[k + 1] - cumulative[k];
    double u = u0 + h * (s - cumulative[k]) / std::max(length_k, 1e-300);
    for (int iteration = 0; iteration < 6; ++iteration) {
      const double residual = cumulative[k] + ArcLength(curve, u0, u) - s;
      u -= residual / std::max(curve.Evaluate(u).d1.norm(), 1e-9);
    }
    knots.push_back(curve.Evaluate(u).value);
  }
  return UniformCubicSpline<2>(std::move(knots), step, closed);
}

}  // namespace

PlannedPath PlanPath(const std::string& path, double plot_size_x_m, double plot_size_y_m,
                     double path_inset_m) {
  const double hx = 0.5 * plot_size_x_m, hy = 0.5 * plot_size_y_m;
  const double a = hx - path_inset_m, b = hy - path_inset_m;
  if (!(a > 1.0 && b > 1.0)) {
    throw Error("platform.path_inset_m: " + std::to_string(path_inset_m) +
                " m leaves no room inside a " + std::to_string(plot_size_x_m) + " x " +
                std::to_string(plot_size_y_m) + " m plot");
  }
  const bool lanes_along_y = plot_size_y_m > plot_size_x_m;
  Corners corners;
  if (path == "loop") {
    corners = LoopCorners(a, b);
  } else if (path == "lawnmower") {
    corners = lanes_along_y ? LawnmowerCorners(b, a, true) : LawnmowerCorners(a, b, false);
  } else if (path == "transect") {
    corners = lanes_along_y ? TransectCorners(hy, a, true) : TransectCorners(hx, b, false);
  } else {
    throw Error("platform.path: must be loop, lawnmower or transect (got \"" + path + "\")");
  }
  std::vector<Vector2d> dense;
  const double step = SampleUniform(Fillet(corners), corners.closed, kDenseSpacingM, &dense);
  dense = GaussianSmooth(dense, kSmoothingSigmaM / step, corners.closed);
  const UniformCubicSpline<2> smooth(std::move(dense), step, corners.closed);
  PlannedPath out;
  out.xy_of_s = ReparameteriseByArcLength(smooth, kKnotSpacingM);
  out.closed = corners.closed;
  return out;
}

std::vector<Eigen::Vector2d> PathPolyline(const PlannedPath& path, double spacing_m) {
  const double length = path.LengthM();
  const long n = std::max(1L, static_cast<long>(std::ceil(length / std::max(spacing_m, 1e-3))));
  std::vector<Eigen::Vector2d> points;
  points.reserve(static_cast<size_t>(n) + 1);
  for (long k = 0; k < n; ++k) points.push_back(path.xy_of_s.Evaluate(length * k / n).value);
  points.push_back(path.closed ? points.front() : path.xy_of_s.Evaluate(length).value);
  return points;
}

}  // namespace forestinv::sim
