// The fast binary PCD reader against PCL's reading of the same bytes: every
// field and type, counts > 1, packed colour, and the cases it leaves to PCL.
#include "forestinv/io/pcd_binary.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>

#include "forestinv/core/error.hpp"
#include "forestinv/io/pcd.hpp"
#include "support/test_support.hpp"

namespace forestinv::io {
namespace {

using forestinv::testing::ScratchDir;
using forestinv::testing::WriteFile;

template <class T>
void Append(std::string& bytes, T v) {
  bytes.append(reinterpret_cast<const char*>(&v), sizeof v);
}

TEST(PcdBinary, ReadsWhatWritePcdWritesWithEveryType) {
  ScratchDir dir;
  PointCloud c;
  for (int i = 0; i < 3000; ++i) c.xyz.emplace_back(0.01 * i, 5.0 - 0.5 * i, std::cos(i));
  const FieldType types[] = {FieldType::kUInt8,  FieldType::kInt8,  FieldType::kUInt16,  FieldType::kInt16,
                             FieldType::kUInt32, FieldType::kInt32, FieldType::kFloat32, FieldType::kFloat64};
  for (int t = 0; t < 8; ++t) {
    auto& f = c.AddField("f" + std::to_string(t), types[t]);
    for (size_t i = 0; i < c.size(); ++i) f[i] = t == 1 || t == 3 || t == 5 ? -double(i % 100) : double(i % 200);
  }
  WritePcd(dir / "zoo.pcd", c);
  PointCloud read;
  ASSERT_TRUE(ReadBinaryPcd(dir / "zoo.pcd", &read));
  ASSERT_EQ(read.size(), c.size());
  for (size_t i = 0; i < c.size(); ++i) {
    EXPECT_NEAR((read.xyz[i] - c.xyz[i]).norm(), 0.0, 1e-5);
  }
  for (int t = 0; t < 8; ++t) {
    const std::string name = "f" + std::to_string(t);
    ASSERT_TRUE(read.HasField(name));
    EXPECT_EQ(read.FindField(name)->type, types[t]);
    EXPECT_EQ(read.Field(name), c.Field(name)) << name;
  }
}

TEST(PcdBinary, UnpacksArraysAndColourLikePcl) {
  ScratchDir dir;
  std::string bytes =
      "VERSION 0.7\nFIELDS x y z rgb n _\nSIZE 4 4 4 4 2 1\nTYPE F F F U U U\nCOUNT 1 1 1 1 2 1\n"
      "WIDTH 2\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 2\nDATA binary\n";
  for (int i = 0; i < 2; ++i) {
    Append(bytes, 1.5f * i);
    Append(bytes, 2.0f);
    Append(bytes, -1.0f);
    Append(bytes, uint32_t(0xFF102030u + i));
    Append(bytes, uint16_t(7 + i));
    Append(bytes, uint16_t(9));
    Append(bytes, uint8_t(0));
  }
  WriteFile(dir / "a.pcd", bytes);
  PointCloud fast;
  ASSERT_TRUE(ReadBinaryPcd(dir / "a.pcd", &fast));
  EXPECT_EQ(fast.Field("red"), (std::vector<double>{0x10, 0x10}));
  EXPECT_EQ(fast.Field("blue"), (std::vector<double>{0x30, 0x31}));
  EXPECT_EQ(fast.Field("n[0]"), (std::vector<double>{7, 8}));
  EXPECT_EQ(fast.Field("n[1]"), (std::vector<double>{9, 9}));
  EXPECT_FALSE(fast.HasField("_"));
  EXPECT_DOUBLE_EQ(fast.xyz[1].x(), 1.5);
}

TEST(PcdBinary, LeavesAsciiAndCompressedToPclAndReportsTruncation) {
  ScratchDir dir;
  WriteFile(dir / "a.pcd", "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 1\nHEIGHT 1\n"
                           "POINTS 1\nDATA ascii\n1 2 3\n");
  PointCloud c;
  EXPECT_FALSE(ReadBinaryPcd(dir / "a.pcd", &c));
  EXPECT_EQ(ReadPcd(dir / "a.pcd").size(), 1u);  // through PCL
  std::string bytes = "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 3\nHEIGHT 1\n"
                      "POINTS 3\nDATA binary\n";
  Append(bytes, 1.0f);
  WriteFile(dir / "short.pcd", bytes);
  try {
    ReadBinaryPcd(dir / "short.pcd", &c);
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("short.pcd: truncated PCD: 3 points of 12 bytes"), std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace forestinv::io
