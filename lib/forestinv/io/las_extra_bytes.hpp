#pragma once
// Internal to the LAS codec (las_*.cpp); the public API is las.hpp. The Extra
// Bytes VLR (LASF_Spec, record 4; LAS 1.4 R15 table 24): fields appended to
// every point record after its standard attributes, described by one
// 192-byte descriptor each. Read from a VLR or an EVLR, written as a VLR.
#include <cstddef>
#include <string>
#include <vector>

#include "forestinv/core/point_cloud.hpp"

namespace forestinv::io::las {

// An Extra Bytes field as the VLR describes it. LAS data types 1–10 are
// uchar, char, ushort, short, ulong, long, ulonglong, longlong, float, double.
struct ExtraField {
  std::string name;
  int record_offset = 0;
  int las_type = 1;
  FieldType type = FieldType::kUInt8;  // as it lands in the PointCloud
  double scale = 1.0, add = 0.0;
};

// Whether a VLR or EVLR header (they agree on the first 20 bytes) announces Extra Bytes.
bool IsExtraBytesRecord(const char* record_header);

// Parses Extra Bytes descriptors; the fields start right after the standard record.
// Throws Error "<path>: bad LAS header: ..." when they do not fit the records.
std::vector<ExtraField> ParseExtraBytes(const std::string& path, const char* data, size_t size,
                                        int standard_length, int record_length);

// The field's value in one point record, scale and offset applied.
double DecodeExtra(const ExtraField& f, const char* record);

// Writes the Extra Bytes VLR (header and one descriptor per field, in order)
// at `vlr`, which holds kVlrHeaderSize + kDescriptorSize * fields.size() zeroed bytes.
void WriteExtraBytesVlr(const std::vector<const PointField*>& fields, char* vlr);

}  // namespace forestinv::io::las
