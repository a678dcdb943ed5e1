#include "forestinv/sim/terrain.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "forestinv/core/error.hpp"
#include "forestinv/sim/scene_random.hpp"

namespace forestinv::sim {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr int kNumWaves = 6;
// Micro-relief lattice spacings (m): hummocks, stones under litter and root
// mounds are 0.5–1 m features; the second octave roughens them.
constexpr double kMicroCell1M = 0.8;
constexpr double kMicroCell2M = 0.37;
constexpr double kMicroOctave2Weight = 0.45;
// Peak value of 2D gradient noise with unit gradients is √½.
constexpr double kNoisePeak = 0.7071;
constexpr float kSoilReflectivity = 0.2f;  // moist soil and needle/leaf litter in the NIR

// Quintic fade (Perlin 2002): C2-continuous, so the height field has a
// continuous normal and curvature across lattice cells.
double Fade(double t) { return t * t * t * (t * (t * 6 - 15) + 10); }
double FadeDerivative(double t) { return 30 * t * t * (t - 1) * (t - 1); }

// One of 16 unit gradient directions for a lattice corner, from a seeded hash.
Eigen::Vector2d LatticeGradient(uint64_t seed, int64_t ix, int64_t iy) {
  const uint64_t h =
      MixSeed(seed ^ MixSeed(static_cast<uint64_t>(ix) * 0x9e3779b97f4a7c15ULL + static_cast<uint64_t>(iy)));
  // Offset by half a step so no gradient is axis-aligned (avoids grid streaks).
  const double a = (static_cast<double>(h & 15u) + 0.5) * (2 * kPi / 16);
  return {std::cos(a), std::sin(a)};
}

// 2D gradient noise at (x, y) in lattice units, with its analytic gradient.
double GradientNoise(uint64_t seed, double x, double y, Eigen::Vector2d* grad) {
  const double fx0 = std::floor(x), fy0 = std::floor(y);
  const auto ix = static_cast<int64_t>(fx0), iy = static_cast<int64_t>(fy0);
  const double fx = x - fx0, fy = y - fy0;
  const Eigen::Vector2d g00 = LatticeGradient(seed, ix, iy);
  const Eigen::Vector2d g10 = LatticeGradient(seed, ix + 1, iy);
  const Eigen::Vector2d g01 = LatticeGradient(seed, ix, iy + 1);
  const Eigen::Vector2d g11 = LatticeGradient(seed, ix + 1, iy + 1);
  const double n00 = g00.dot(Eigen::Vector2d(fx, fy));
  const double n10 = g10.dot(Eigen::Vector2d(fx - 1, fy));
  const double n01 = g01.dot(Eigen::Vector2d(fx, fy - 1));
  const double n11 = g11.dot(Eigen::Vector2d(fx - 1, fy - 1));
  const double u = Fade(fx), v = Fade(fy);
  const double du = FadeDerivative(fx), dv = FadeDerivative(fy);
  const double w00 = (1 - u) * (1 - v), w10 = u * (1 - v), w01 = (1 - u) * v, w11 = u * v;
  const double value = w00 * n00 + w10 * n10 + w01 * n01 + w11 * n11;
  *grad = w00 * g00 + w10 * g10 + w01 * g01 + w11 * g11;
  grad->x() += du * ((1 - v) * (n10 - n00) + v * (n11 - n01));
  grad->y() += dv * ((1 - u) * (n01 - n00) + u * (n11 - n10));
  return value;
}

}  // namespace

Terrain::Terrain(const config::SceneOptions& options, uint64_t seed) : options_(options), seed_(seed) {
  std::string why;
  if (!options.Check(&why)) throw Error("scene." + why);
  // The plane descends towards the azimuth: its gradient points the other way.
  const double tan_slope = std::tan(options.slope_deg * kPi / 180);
  const double azimuth = options.slope_azimuth_deg * kPi / 180;
  slope_gx_ = -tan_slope * std::cos(azimuth);
  slope_gy_ = -tan_slope * std::sin(azimuth);

  SceneRng rng(seed, SceneStream::kTerrain, 0);
  double weight_sq = 0;
  double weights[kNumWaves];
  for (int i = 0; i < kNumWaves; ++i) {
    Wave& w = waves_[i];
    // Wavelengths spread over ×0.67–1.5 of the nominal one so the sum does
    // not look periodic; directions and phases uniform.
    const double wavelength = options.undulation_wavelength_m * std::exp(rng.Uniform(-0.4, 0.4));
    const double direction = rng.Uniform(0, 2 * kPi);
    w.kx = 2 * kPi / wavelength * std::cos(direction);
    w.ky = 2 * kPi / wavelength * std::sin(direction);
    w.phase = rng.Uniform(0, 2 * kPi);
    weights[i] = rng.Uniform(0.5, 1.0);
    weight_sq += weights[i] * weights[i];
  }
  // Σ a_i² = A²: the sum has the variance of one sinusoid of amplitude A.
  for (int i = 0; i < kNumWaves; ++i) {
    waves_[i].amplitude = options.undulation_amplitude_m * weights[i] / std::sqrt(weight_sq);
  }
  noise_seed_ = rng.Bits();
  micro_gain_m_ = options.micro_relief_m / (kNoisePeak * (1 + kMicroOctave2Weight));
}

double Terrain::HeightAndGradient(double x_m, double y_m, Eigen::Vector2d* gradient) const {
  double z = slope_gx_ * x_m + slope_gy_ * y_m;
  Eigen::Vector2d g(slope_gx_, slope_gy_);
  for (const Wave& w : waves_) {
    const double arg = w.kx * x_m + w.ky * y_m + w.phase;
    z += w.amplitude * std::sin(arg);
    g += w.amplitude * std::cos(arg) * Eigen::Vector2d(w.kx, w.ky);
  }
  if (micro_gain_m_ > 0) {
    Eigen::Vector2d g1, g2;
    const double n1 = GradientNoise(noise_seed_, x_m / kMicroCell1M, y_m / kMicroCell1M, &g1);
    const double n2 = GradientNoise(noise_seed_ ^ 0x5bd1e995ULL, x_m / kMicroCell2M, y_m / kMicroCell2M, &g2);
    z += micro_gain_m_ * (n1 + kMicroOctave2Weight * n2);
    g += micro_gain_m_ * (g1 / kMicroCell1M + kMicroOctave2Weight * g2 / kMicroCell2M);
  }
  if (gradient != nullptr) *gradient = g;
  return z;
}

double Terrain::HeightAt(double x_m, double y_m) const { return HeightAndGradient(x_m, y_m, nullptr); }

Eigen::Vector3d Terrain::NormalAt(double x_m, double y_m) const {
  Eigen::Vector2d g;
  HeightAndGradient(x_m, y_m, &g);
  return Eigen::Vector3d(-g.x(), -g.y(), 1.0).normalized();
}

double Terrain::HalfExtentX() const { return options_.plot_size_x_m / 2 + options_.margin_m; }
double Terrain::HalfExtentY() const { return options_.plot_size_y_m / 2 + options_.margin_m; }

void Terrain::AppendMesh(SceneGeometry* geometry) const {
  const double hx = HalfExtentX(), hy = HalfExtentY();
  // Round the cell so the grid ends exactly on the meshed area's edge.
  const int nx = std::max(1, static_cast<int>(std::ceil(2 * hx / options_.terrain_cell_m - 1e-9)));
  const int ny = std::max(1, static_cast<int>(std::ceil(2 * hy / options_.terrain_cell_m - 1e-9)));
  const double cx = 2 * hx / nx, cy = 2 * hy / ny;
  const uint32_t tag = geometry->AddTag({SemanticClass::kGround, -1, kSoilReflectivity});
  const int first = static_cast<int>(geometry->vertices.size());
  geometry->vertices.reserve(geometry->vertices.size() + static_cast<size_t>(nx + 1) * (ny + 1));
  for (int j = 0; j <= ny; ++j) {
    const double y = -hy + j * cy;
    for (int i = 0; i <= nx; ++i) {
      const double x = -hx + i * cx;
      geometry->AddVertex(Eigen::Vector3d(x, y, HeightAt(x, y)).cast<float>());
    }
  }
  const auto index = [&](int i, int j) { return first + j * (nx + 1) + i; };
  geometry->triangles.reserve(geometry->triangles.size() + 2 * static_cast<size_t>(nx) * ny);
  for (int j = 0; j < ny; ++j) {
    for (int i = 0; i < nx; ++i) {
      const int a = index(i, j), b = index(i + 1, j), c = index(i + 1, j + 1), d = index(i, j + 1);
      // Alternate the diagonal in a checkerboard so the mesh has no preferred
      // direction; both triangles are counter-clockwise seen from above.
      if ((i + j) % 2 == 0) {
        geometry->AddIndexedTriangle(a, b, c, tag);
        geometry->AddIndexedTriangle(a, c, d, tag);
      } else {
        geometry->AddIndexedTriangle(a, b, d, tag);
        geometry->AddIndexedTriangle(b, c, d, tag);
      }
    }
  }
}

}  // namespace forestinv::sim
