// PNG through libpng: round trips of grey, RGB and RGBA, and bad input.
#include "forestinv/io/png.hpp"

#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "forestinv/core/error.hpp"
#include "support/test_support.hpp"

namespace forestinv::io {
namespace {

using forestinv::testing::ScratchDir;

TEST(PngTest, RoundTripsGreyRgbAndRgba) {
  const std::vector<uint8_t> grey = {0, 128, 255, 7, 8, 9};
  int w = 0, h = 0;
  std::vector<uint8_t> rgb = DecodePngRgb(EncodePng(3, 2, 1, grey), &w, &h);
  EXPECT_EQ(w, 3);
  EXPECT_EQ(h, 2);
  EXPECT_EQ(rgb, (std::vector<uint8_t>{0, 0, 0, 128, 128, 128, 255, 255, 255, 7, 7, 7, 8, 8, 8, 9, 9, 9}));
  const std::vector<uint8_t> colour = {1, 2, 3, 250, 251, 252};
  EXPECT_EQ(DecodePngRgb(EncodePng(1, 2, 3, colour), &w, &h), colour);
  EXPECT_EQ(w, 1);
  EXPECT_EQ(h, 2);
  // Alpha is composited on black: opaque pixels stay, a transparent one is black.
  rgb = DecodePngRgb(EncodePng(2, 1, 4, {10, 20, 30, 255, 10, 20, 30, 0}), &w, &h);
  EXPECT_EQ(rgb, (std::vector<uint8_t>{10, 20, 30, 0, 0, 0}));
  // The same pixels give the same bytes (reports are compared across runs).
  EXPECT_EQ(EncodePng(1, 2, 3, colour), EncodePng(1, 2, 3, colour));
}

TEST(PngTest, BadInputIsAnErrorNamingIt) {
  EXPECT_THROW(EncodePng(2, 2, 3, {1, 2, 3}, "x.png"), Error);
  EXPECT_THROW(EncodePng(2, 2, 2, std::vector<uint8_t>(8), "x.png"), Error);
  int w = 0, h = 0;
  try {
    DecodePngRgb({'n', 'o', 't', ' ', 'p', 'n', 'g'}, &w, &h);
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("not a PNG image (7 bytes"), std::string::npos) << e.what();
  }
  EXPECT_THROW(DecodePngRgb({}, &w, &h), Error);
  ScratchDir dir;
  try {
    WritePng(dir / "absent/x.png", 1, 1, 1, {0});
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find(dir / "absent/x.png" + ": cannot write"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace forestinv::io
