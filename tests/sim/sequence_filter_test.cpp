#include "forestinv/sim/sequence_filter.hpp"

#include <gtest/gtest.h>

#include <Eigen/Core>
#include <cmath>

namespace forestinv::sim {
namespace {

TEST(SequenceFilterTest, KeepsConstantsAndOpenLinesExactly) {
  const std::vector<double> constant(50, 3.25);
  for (bool closed : {false, true}) {
    for (double v : GaussianSmooth(constant, 4.0, closed)) EXPECT_NEAR(v, 3.25, 1e-12);
  }
  std::vector<Eigen::Vector2d> line;
  for (int k = 0; k < 40; ++k) line.emplace_back(0.5 * k, 2.0 - 0.25 * k);
  const auto smoothed = GaussianSmooth(line, 3.0, false);
  for (size_t k = 0; k < line.size(); ++k) EXPECT_NEAR((smoothed[k] - line[k]).norm(), 0, 1e-12);
}

TEST(SequenceFilterTest, ClosedSinusoidIsAttenuatedLikeAGaussian) {
  // Frequency response of a Gaussian of σ samples: exp(−σ²ω²/2).
  const int n = 200;
  const double omega = 6.283185307179586 * 3 / n, sigma = 5.0;
  std::vector<double> wave(n);
  for (int k = 0; k < n; ++k) wave[k] = std::sin(omega * k);
  const auto smoothed = GaussianSmooth(wave, sigma, true);
  const double gain = std::exp(-0.5 * sigma * sigma * omega * omega);
  for (int k = 0; k < n; ++k) EXPECT_NEAR(smoothed[k], gain * wave[k], 2e-4) << k;
}

TEST(SequenceFilterTest, OpenEndsStayPutAndShortSequencesWork) {
  std::vector<double> noisy = {1, 5, -2, 7, 0, 3, 9};
  const auto smoothed = GaussianSmooth(noisy, 2.0, false);
  EXPECT_DOUBLE_EQ(smoothed.front(), 1.0);
  EXPECT_DOUBLE_EQ(smoothed.back(), 9.0);
  // The middle is pulled towards the mean.
  EXPECT_LT(std::abs(smoothed[3] - 3.286), std::abs(noisy[3] - 3.286));
  const auto closed = GaussianSmooth(std::vector<double>{1, 2, 3}, 10.0, true);
  ASSERT_EQ(closed.size(), 3u);
  EXPECT_TRUE(GaussianSmooth(std::vector<double>{}, 1.0, true).empty());
}

}  // namespace
}  // namespace forestinv::sim
