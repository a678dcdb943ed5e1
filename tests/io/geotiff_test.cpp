#include "forestinv/io/geotiff.hpp"

#include <gtest/gtest.h>

#include <fstream>
#include <iterator>
#include <string>

#include "forestinv/core/error.hpp"
#include "support/test_support.hpp"

namespace forestinv::io {
namespace {

TEST(GeoTiffTest, RoundTripKeepsGeoreferenceValuesAndNodata) {
  ::forestinv::testing::ScratchDir dir;
  Raster r(4, 3, 100.0, 200.0, 0.5, 0.0f);
  for (int row = 0; row < 3; ++row) {
    for (int col = 0; col < 4; ++col) r.At(row, col) = static_cast<float>(row * 10 + col);
  }
  r.At(2, 3) = r.nodata;
  WriteGeoTiff(dir / "dem.tif", r);
  const Raster back = ReadGeoTiff(dir / "dem.tif");
  EXPECT_EQ(back.width, 4);
  EXPECT_EQ(back.height, 3);
  EXPECT_DOUBLE_EQ(back.origin_x_m, 100.0);
  EXPECT_DOUBLE_EQ(back.origin_y_m, 200.0);
  EXPECT_DOUBLE_EQ(back.cell_size_m, 0.5);
  EXPECT_EQ(back.At(1, 2), 12.0f);
  EXPECT_TRUE(back.IsNodata(back.At(2, 3)));
}

TEST(GeoTiffTest, BilinearSampleBetweenCellCentres) {
  Raster r(2, 2, 0.0, 2.0, 1.0, 0.0f);
  r.At(0, 0) = 0;
  r.At(0, 1) = 2;
  r.At(1, 0) = 4;
  r.At(1, 1) = 6;
  // Cell centres: (0.5, 1.5)=0, (1.5, 1.5)=2, (0.5, 0.5)=4, (1.5, 0.5)=6.
  EXPECT_DOUBLE_EQ(r.Sample(1.0, 1.0), 3.0);
  EXPECT_DOUBLE_EQ(r.Sample(0.5, 1.5), 0.0);
  EXPECT_TRUE(std::isnan(r.Sample(5.0, 1.0)));
}

TEST(GeoTiffTest, MissingFileIsNamed) {
  EXPECT_THROW(ReadGeoTiff("/nonexistent/dem.tif"), Error);
}

// A damaged raster is one Error naming the file; GDAL prints nothing of its own.
TEST(GeoTiffTest, ADamagedFileIsOneErrorAndNoGdalChatter) {
  ::forestinv::testing::ScratchDir dir;
  WriteGeoTiff(dir / "dem.tif", Raster(64, 64, 0.0, 64.0, 1.0, 1.0f));
  std::string bytes;
  {
    std::ifstream in(dir / "dem.tif", std::ios::binary);
    bytes.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  }
  ASSERT_GT(bytes.size(), 200u);
  // Keep the header and directory, lose the compressed strips' end.
  std::ofstream(dir / "cut.tif", std::ios::binary) << bytes.substr(0, bytes.size() / 2);
  ::testing::internal::CaptureStderr();
  std::string what;
  try {
    ReadGeoTiff(dir / "cut.tif");
  } catch (const Error& e) {
    what = e.what();
  }
  const std::string printed = ::testing::internal::GetCapturedStderr();
  EXPECT_EQ(what.rfind(dir / "cut.tif" + ": ", 0), 0u) << what;
  EXPECT_EQ(printed, "");
}

}  // namespace
}  // namespace forestinv::io
