// The taper check: a straight taper passes, off-line and too-steep slices are
// dropped, and what cannot be decided is left for the stem fit to flag.
#include "forestinv/trees/taper_check.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

namespace forestinv::trees {
namespace {

std::vector<TaperSlice> Line(double r0, double slope) {
  std::vector<TaperSlice> s;
  for (double o : {-0.2, -0.1, 0.0, 0.1, 0.2}) s.push_back({o, r0 + slope * o, 100});
  return s;
}

TEST(TaperCheckTest, StraightTaperKeepsEverySlice) {
  const TaperFit fit = FitTaper(Line(0.15, -0.01), 0.008, 0.08);
  ASSERT_TRUE(fit.valid);
  EXPECT_EQ(fit.num_used, 5);
  EXPECT_NEAR(fit.radius_at_zero_m, 0.15, 1e-12);
  EXPECT_NEAR(fit.slope, -0.01, 1e-12);
  EXPECT_NEAR(fit.max_residual_m, 0, 1e-12);
  EXPECT_TRUE(fit.reason.empty());
}

TEST(TaperCheckTest, OffLineSliceIsDropped) {
  auto s = Line(0.15, -0.01);
  s[3].radius_m += 0.02;
  const TaperFit fit = FitTaper(s, 0.008, 0.08);
  EXPECT_EQ(fit.num_used, 4);
  EXPECT_FALSE(fit.used[3]);
  EXPECT_NEAR(fit.radius_at_zero_m, 0.15, 1e-12);
  EXPECT_THAT(fit.reason, ::testing::HasSubstr("off the taper line"));
}

// Weights pull the line towards well-supported slices.
TEST(TaperCheckTest, WeightsCount) {
  std::vector<TaperSlice> s{{-0.1, 0.150, 300}, {0.1, 0.154, 100}};
  const TaperFit fit = FitTaper(s, 0.008, 0.08);
  EXPECT_EQ(fit.num_used, 2);
  EXPECT_NEAR(fit.radius_at_zero_m, 0.152, 1e-12);  // the line through both, at 0
  std::vector<TaperSlice> flat{{0.0, 0.150, 300}, {0.0, 0.154, 100}};
  EXPECT_NEAR(FitTaper(flat, 0.008, 0.08).radius_at_zero_m, 0.151, 1e-12);  // weighted mean
}

// Two slices 4 cm apart in radius over 0.2 m of stem: 0.2 m/m of taper is not
// a stem. The better-supported slice is kept.
TEST(TaperCheckTest, TwoSlicesTooSteepKeepTheBetterOne) {
  std::vector<TaperSlice> s{{-0.1, 0.15, 50}, {0.1, 0.19, 200}};
  const TaperFit fit = FitTaper(s, 0.008, 0.08);
  EXPECT_EQ(fit.num_used, 1);
  EXPECT_TRUE(fit.used[1]);
  EXPECT_NEAR(fit.radius_at_zero_m, 0.19, 1e-12);
  EXPECT_THAT(fit.reason, ::testing::HasSubstr("taper of"));
}

// A step in the radius: slices drop until two remain, fewer than a stem fit needs.
TEST(TaperCheckTest, StepLeavesTooFewSlices) {
  std::vector<TaperSlice> s{
      {-0.2, 0.15, 100}, {-0.1, 0.15, 100}, {0, 0.12, 100}, {0.1, 0.12, 100}, {0.2, 0.12, 100}};
  const TaperFit fit = FitTaper(s, 0.008, 0.08);
  EXPECT_LT(fit.num_used, 3);
  EXPECT_TRUE(fit.valid);
}

TEST(TaperCheckTest, SingleAndZeroWeightSlices) {
  const TaperFit one = FitTaper({{0.2, 0.11, 10}}, 0.008, 0.08);
  EXPECT_EQ(one.num_used, 1);
  EXPECT_EQ(one.radius_at_zero_m, 0.11);
  EXPECT_EQ(one.slope, 0);
  const TaperFit none = FitTaper({{0.0, 0.11, 0}}, 0.008, 0.08);
  EXPECT_FALSE(none.valid);
  EXPECT_FALSE(FitTaper({}, 0.008, 0.08).valid);
}

}  // namespace
}  // namespace forestinv::trees
