#include "forestinv/dem/hillshade.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace forestinv::dem {
namespace {

// A planar DEM with gradient (dz/dx east, dz/dy north).
Raster PlaneDem(double gx, double gy, int size = 12, double cell = 0.5) {
  Raster dem(size, size, 0.0, size * cell, cell, 0.0f);
  for (int r = 0; r < size; ++r) {
    for (int c = 0; c < size; ++c) dem.At(r, c) = static_cast<float>(gx * dem.CellCentreX(c) + gy * dem.CellCentreY(r));
  }
  return dem;
}

uint8_t Centre(const HillshadeImage& image) { return image.values[6 * image.width + 6]; }

TEST(HillshadeTest, FlatGroundIsLitBySineOfTheSunAltitude) {
  const HillshadeImage image = Hillshade(PlaneDem(0, 0));
  EXPECT_EQ(image.width, 12);
  EXPECT_EQ(image.height, 12);
  // 1 + 254·sin 45° = 180.6; every cell, edges included (edges replicate the centre).
  for (uint8_t v : image.values) EXPECT_EQ(v, 181);
  EXPECT_EQ(Centre(Hillshade(PlaneDem(0, 0), 315, 90)), 255);
}

TEST(HillshadeTest, SlopeFacingTheSunIsBrightAndFacingAwayIsDark) {
  // Default sun from the north-west at 45°. A 45° slope whose normal points at
  // the sun (ground rising to the south-east) is fully lit; ground rising to
  // the north-west at 45° faces directly away.
  const double g = std::tan(M_PI / 4) / std::sqrt(2.0);
  EXPECT_EQ(Centre(Hillshade(PlaneDem(g, -g))), 255);
  EXPECT_EQ(Centre(Hillshade(PlaneDem(-g, g))), 1);
  // A gentler slope towards the sun is brighter than flat, away darker.
  const uint8_t flat = Centre(Hillshade(PlaneDem(0, 0)));
  EXPECT_GT(Centre(Hillshade(PlaneDem(0.1, -0.1))), flat);
  EXPECT_LT(Centre(Hillshade(PlaneDem(-0.1, 0.1))), flat);
  // Horn's gradient of a plane is exact: 20° rising east under a sun in the west
  // (azimuth 270°, altitude 45°): cos of the angle between normal and sun.
  const double slope = 20 * M_PI / 180;
  const double expected = std::cos(M_PI / 4 - slope);
  EXPECT_EQ(Centre(Hillshade(PlaneDem(std::tan(slope), 0), 270, 45)), 1 + std::lround(254 * expected));
}

TEST(HillshadeTest, NodataCellsAreZeroAndDoNotDarkenTheirNeighbours) {
  Raster dem = PlaneDem(0, 0);
  dem.At(6, 6) = dem.nodata;
  dem.At(6, 7) = NAN;
  const HillshadeImage image = Hillshade(dem);
  EXPECT_EQ(image.values[6 * 12 + 6], 0);
  EXPECT_EQ(image.values[6 * 12 + 7], 0);
  EXPECT_EQ(image.values[6 * 12 + 5], 181);
  EXPECT_EQ(image.values[5 * 12 + 6], 181);
}

}  // namespace
}  // namespace forestinv::dem
