#pragma once
// Fixtures shared by the LAS tests (las_*_test.cpp): byte access to a file's
// contents, a synthetic cloud with every kind of field the pipeline writes,
// and a LAS 1.2 file written byte by byte.
#include <cstdint>
#include <cstring>
#include <string>

#include "forestinv/core/error.hpp"
#include "forestinv/core/point_cloud.hpp"
#include "forestinv/io/las.hpp"

namespace forestinv::io::las_test {

template <class T>
void Put(std::string& bytes, size_t at, T v) {
  std::memcpy(&bytes[at], &v, sizeof v);
}
template <class T>
T Get(const std::string& bytes, size_t at) {
  T v;
  std::memcpy(&v, &bytes[at], sizeof v);
  return v;
}

// A cloud with every kind of field the pipeline writes, at UTM-like coordinates.
inline PointCloud SyntheticCloud(bool with_rgb) {
  PointCloud cloud;
  const int n = 500;
  for (int i = 0; i < n; ++i) cloud.xyz.emplace_back(612345.678 + 0.013 * i, 5112345.5 - 0.007 * i, 230.25 + 0.001 * i);
  auto& intensity = cloud.AddField("intensity", FieldType::kUInt16);
  auto& cls = cloud.AddField("classification", FieldType::kUInt8);
  auto& gps = cloud.AddField("gps_time", FieldType::kFloat64);
  auto& rn = cloud.AddField("return_number", FieldType::kUInt8);
  auto& nr = cloud.AddField("number_of_returns", FieldType::kUInt8);
  for (int i = 0; i < n; ++i) {
    intensity[size_t(i)] = (i * 131) % 65536;
    cls[size_t(i)] = i % 7;
    gps[size_t(i)] = 1.7e9 + i * 1e-5;
    rn[size_t(i)] = 1 + i % 3;
    nr[size_t(i)] = 3;
  }
  if (with_rgb) {
    auto& red = cloud.AddField("red", FieldType::kUInt16);
    for (int i = 0; i < n; ++i) red[size_t(i)] = 1000 + i;
  }
  auto& label = cloud.AddField("label", FieldType::kUInt8);
  auto& tree = cloud.AddField("tree_id", FieldType::kInt32);
  auto& height = cloud.AddField("height_m", FieldType::kFloat32);
  auto& ring = cloud.AddField("ring", FieldType::kUInt16);
  auto& dt = cloud.AddField("time_offset_ns", FieldType::kInt32);
  auto& wide = cloud.AddField("range_m", FieldType::kFloat64);
  for (int i = 0; i < n; ++i) {
    label[size_t(i)] = i % 4;
    tree[size_t(i)] = i % 5 == 0 ? -1 : i / 5;
    height[size_t(i)] = double(float(0.1 * i));
    ring[size_t(i)] = i % 128;
    dt[size_t(i)] = -50'000'000 + 200'000 * i;
    wide[size_t(i)] = 1.0 / (i + 1);
  }
  return cloud;
}

// LAS 1.2 format 1 written byte by byte: gps time, an undocumented extra byte
// pair, a scaled int16 and a deprecated 3-float array.
inline std::string HandMadeLas12() {
  const int record = 28 + 2 + 2 + 12;
  const int vlr = 54 + 3 * 192;
  std::string b(227 + vlr + 2 * record, '\0');
  std::memcpy(&b[0], "LASF", 4);
  b[24] = 1;
  b[25] = 2;
  Put<uint16_t>(b, 94, 227);
  Put<uint32_t>(b, 96, 227 + vlr);
  Put<uint32_t>(b, 100, 1);
  b[104] = 1;
  Put<uint16_t>(b, 105, record);
  Put<uint32_t>(b, 107, 2);
  for (int a = 0; a < 3; ++a) Put<double>(b, 131 + 8 * a, 0.01);
  Put<double>(b, 155, 100.0);
  Put<double>(b, 163, 200.0);
  size_t v = 227;
  std::memcpy(&b[v + 2], "LASF_Spec", 9);
  Put<uint16_t>(b, v + 18, 4);
  Put<uint16_t>(b, v + 20, 3 * 192);
  size_t d = v + 54;
  b[d + 2] = 0;  // undocumented
  b[d + 3] = 2;  // ... 2 bytes
  d += 192;
  b[d + 2] = 4;     // short
  b[d + 3] = 0x08;  // scale present
  std::memcpy(&b[d + 4], "height_cm", 9);
  Put<double>(b, d + 112, 0.5);
  d += 192;
  b[d + 2] = 29;  // 3 × float
  std::memcpy(&b[d + 4], "normal", 6);
  for (int p = 0; p < 2; ++p) {
    const size_t r = 227 + vlr + size_t(p) * record;
    Put<int32_t>(b, r, 1234 + p);
    Put<int32_t>(b, r + 4, -500);
    Put<int32_t>(b, r + 8, 7);
    Put<uint16_t>(b, r + 12, 900);
    b[r + 14] = char(2 | (4 << 3));  // return 2 of 4
    b[r + 15] = char(5 | 0x80);      // class 5, withheld flag set
    Put<double>(b, r + 20, 42.5 + p);
    Put<uint16_t>(b, r + 28, 0xBEEF);  // undocumented bytes
    Put<int16_t>(b, r + 30, int16_t(-7 + p));
    Put<float>(b, r + 32, 0.25f);
    Put<float>(b, r + 36, -1.0f);
    Put<float>(b, r + 40, 3.0f);
  }
  return b;
}

// The message of the Error ReadLas throws on `path`, or "(no error)".
inline std::string ErrorOf(const std::string& path) {
  try {
    ReadLas(path);
  } catch (const Error& e) {
    return e.what();
  }
  return "(no error)";
}

}  // namespace forestinv::io::las_test
