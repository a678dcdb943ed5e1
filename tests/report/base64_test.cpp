// Base64 against the test vectors of RFC 4648 §10.
#include "forestinv/report/base64.hpp"

#include <gtest/gtest.h>

namespace forestinv::report {
namespace {

std::vector<uint8_t> Bytes(const std::string& s) { return {s.begin(), s.end()}; }

TEST(Base64Test, Rfc4648Vectors) {
  EXPECT_EQ(Base64Encode(Bytes("")), "");
  EXPECT_EQ(Base64Encode(Bytes("f")), "Zg==");
  EXPECT_EQ(Base64Encode(Bytes("fo")), "Zm8=");
  EXPECT_EQ(Base64Encode(Bytes("foo")), "Zm9v");
  EXPECT_EQ(Base64Encode(Bytes("foob")), "Zm9vYg==");
  EXPECT_EQ(Base64Encode(Bytes("fooba")), "Zm9vYmE=");
  EXPECT_EQ(Base64Encode(Bytes("foobar")), "Zm9vYmFy");
}

TEST(Base64Test, HighBytesUseTheLastDigits) {
  // 0xFB 0xFF 0xBF = 111110 111111 111110 111111: digits 62 and 63 are '+' and '/'.
  EXPECT_EQ(Base64Encode({0xFB, 0xFF, 0xBF}), "+/+/");
  EXPECT_EQ(Base64Encode({0x00, 0x00, 0x00}), "AAAA");
  EXPECT_EQ(Base64Encode({0xFF}), "/w==");
}

// Decoding by the RFC's definition, written independently of the encoder:
// each digit's index in the alphabet, 6 bits at a time, '=' ends the data.
std::vector<uint8_t> Decode(const std::string& text) {
  const std::string alphabet = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::vector<uint8_t> out;
  uint32_t bits = 0;
  int n_bits = 0;
  for (char c : text) {
    if (c == '=') break;
    bits = (bits << 6) | static_cast<uint32_t>(alphabet.find(c));
    n_bits += 6;
    if (n_bits >= 8) {
      n_bits -= 8;
      out.push_back(static_cast<uint8_t>((bits >> n_bits) & 0xFF));
    }
  }
  return out;
}

TEST(Base64Test, EveryLengthRoundTrips) {
  std::vector<uint8_t> bytes;
  for (int n = 0; n < 300; ++n) {
    const std::string text = Base64Encode(bytes);
    EXPECT_EQ(text.size(), (bytes.size() + 2) / 3 * 4);
    EXPECT_EQ(Decode(text), bytes) << n;
    bytes.push_back(static_cast<uint8_t>((n * 97 + 13) & 0xFF));
  }
}

TEST(Base64Test, DataUri) { EXPECT_EQ(DataUri("image/png", Bytes("foo")), "data:image/png;base64,Zm9v"); }

}  // namespace
}  // namespace forestinv::report
