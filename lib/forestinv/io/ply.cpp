#include "forestinv/io/ply.hpp"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "forestinv/core/error.hpp"
#include "forestinv/io/cloud_file.hpp"

namespace forestinv::io {
namespace {

constexpr size_t kBlockBytes = size_t{4} << 20;

struct PlyProperty {
  std::string name;
  FieldType type = FieldType::kFloat32;  // the scalar, or the item type of a list
  bool is_list = false;
  FieldType count_type = FieldType::kUInt8;
};

struct PlyElement {
  std::string name;
  uint64_t count = 0;
  std::vector<PlyProperty> properties;
};

struct PlyHeader {
  PlyEncoding encoding = PlyEncoding::kAscii;
  std::vector<PlyElement> elements;
  uint64_t body_offset = 0;
};

bool ParseType(const std::string& s, FieldType* type) {
  static const std::pair<const char*, FieldType> kTypes[] = {
      {"char", FieldType::kInt8},     {"int8", FieldType::kInt8},       {"uchar", FieldType::kUInt8},
      {"uint8", FieldType::kUInt8},   {"short", FieldType::kInt16},     {"int16", FieldType::kInt16},
      {"ushort", FieldType::kUInt16}, {"uint16", FieldType::kUInt16},   {"int", FieldType::kInt32},
      {"int32", FieldType::kInt32},   {"uint", FieldType::kUInt32},     {"uint32", FieldType::kUInt32},
      {"float", FieldType::kFloat32}, {"float32", FieldType::kFloat32}, {"double", FieldType::kFloat64},
      {"float64", FieldType::kFloat64}};
  for (const auto& [name, t] : kTypes) {
    if (s == name) {
      *type = t;
      return true;
    }
  }
  return false;
}

const char* PlyTypeName(FieldType type) {
  switch (type) {
    case FieldType::kInt8: return "char";
    case FieldType::kUInt8: return "uchar";
    case FieldType::kInt16: return "short";
    case FieldType::kUInt16: return "ushort";
    case FieldType::kInt32: return "int";
    case FieldType::kUInt32: return "uint";
    case FieldType::kFloat32: return "float";
    case FieldType::kFloat64: return "double";
  }
  return "double";
}

PlyHeader ParseHeader(const std::string& path, std::ifstream& in) {
  PlyHeader header;
  std::string line;
  int line_number = 0;
  auto bad = [&](const std::string& why) {
    return Error(path + ": bad PLY header line " + std::to_string(line_number) + ": " + why);
  };
  bool have_format = false;
  while (true) {
    if (!std::getline(in, line)) throw Error(path + ": bad PLY header: no end_header line");
    ++line_number;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line_number == 1) {
      if (line != "ply") throw Error(path + ": not a PLY file (first line is not \"ply\")");
      continue;
    }
    std::istringstream words(line);
    std::string keyword;
    words >> keyword;
    if (keyword == "end_header") break;
    if (keyword.empty() || keyword == "comment" || keyword == "obj_info") continue;
    if (keyword == "format") {
      std::string encoding, version;
      words >> encoding >> version;
      if (encoding == "ascii") header.encoding = PlyEncoding::kAscii;
      else if (encoding == "binary_little_endian") header.encoding = PlyEncoding::kBinaryLittleEndian;
      else if (encoding == "binary_big_endian") header.encoding = PlyEncoding::kBinaryBigEndian;
      else throw bad("unknown format '" + encoding + "'");
      have_format = true;
    } else if (keyword == "element") {
      PlyElement element;
      if (!(words >> element.name >> element.count)) throw bad("expected 'element <name> <count>'");
      header.elements.push_back(element);
    } else if (keyword == "property") {
      if (header.elements.empty()) throw bad("property before any element");
      PlyProperty p;
      std::string type;
      words >> type;
      if (type == "list") {
        std::string count_type, item_type;
        words >> count_type >> item_type >> p.name;
        p.is_list = true;
        if (!ParseType(count_type, &p.count_type) || !ParseType(item_type, &p.type)) {
          throw bad("unknown list types '" + count_type + " " + item_type + "'");
        }
      } else {
        words >> p.name;
        if (!ParseType(type, &p.type)) throw bad("unknown property type '" + type + "'");
      }
      if (p.name.empty()) throw bad("property without a name");
      header.elements.back().properties.push_back(p);
    } else {
      throw bad("unknown keyword '" + keyword + "'");
    }
  }
  if (!have_format) throw Error(path + ": bad PLY header: no format line");
  header.body_offset = uint64_t(in.tellg());
  return header;
}

// Hands out the body in pieces from a large buffer, so rows are not read one syscall each.
class BinarySource {
 public:
  // `body_bytes`: what the file holds after the header, so that a damaged
  // length never makes the buffer grow past the file.
  BinarySource(std::ifstream& in, const std::string& path, uint64_t body_bytes)
      : in_(in), path_(path), buffer_(std::min<uint64_t>(kBlockBytes, body_bytes)), left_(body_bytes) {}

  const char* Take(size_t n) {
    if (end_ - pos_ < n) Refill(n);
    const char* p = buffer_.data() + pos_;
    pos_ += n;
    return p;
  }

 private:
  void Refill(size_t n) {
    if (n - (end_ - pos_) > left_) throw Error(path_ + ": PLY data ends early (truncated file?)");
    std::memmove(buffer_.data(), buffer_.data() + pos_, end_ - pos_);
    end_ -= pos_;
    pos_ = 0;
    if (buffer_.size() < n) buffer_.resize(n);
    in_.read(buffer_.data() + end_, std::streamsize(std::min<uint64_t>(buffer_.size() - end_, left_)));
    end_ += size_t(in_.gcount());
    left_ -= uint64_t(in_.gcount());
    if (end_ < n) throw Error(path_ + ": PLY data ends early (truncated file?)");
  }

  std::ifstream& in_;
  const std::string& path_;
  std::vector<char> buffer_;
  uint64_t left_;  // bytes of the file not read yet
  size_t pos_ = 0, end_ = 0;
};

// Decodes one binary scalar; big-endian values are reversed first (the host is little-endian).
double LoadPly(FieldType type, const char* p, bool swap) {
  if (!swap) return LoadValue(type, p);
  char tmp[8];
  const int size = FieldTypeSize(type);
  for (int b = 0; b < size; ++b) tmp[b] = p[size - 1 - b];
  return LoadValue(type, tmp);
}

// Whitespace-separated numbers of an ascii body.
class AsciiSource {
 public:
  AsciiSource(std::string text, const std::string& path) : text_(std::move(text)), path_(path) {}
  size_t size() const { return text_.size(); }

  double Next() {
    const char* end = text_.data() + text_.size();
    while (pos_ < text_.size() && std::isspace(static_cast<unsigned char>(text_[pos_]))) ++pos_;
    if (pos_ == text_.size()) throw Error(path_ + ": PLY data ends early (truncated file?)");
    double v = 0;
    const char* start = text_.data() + pos_;
    const auto [ptr, ec] = std::from_chars(start, end, v);
    if (ec != std::errc()) {
      // from_chars rejects a leading '+', which some writers emit; strtod accepts it.
      char* stop = nullptr;
      v = std::strtod(start, &stop);
      if (stop == start) throw Error(path_ + ": bad PLY ascii value near byte " + std::to_string(pos_));
      pos_ += size_t(stop - start);
      return v;
    }
    pos_ += size_t(ptr - start);
    return v;
  }

 private:
  std::string text_;
  const std::string& path_;
  size_t pos_ = 0;
};

// The fewest bytes one row of `element` can take: binary, its scalars and
// list counts; ascii, one digit and a separator per value.
uint64_t MinRowBytes(const PlyElement& element, PlyEncoding encoding) {
  uint64_t bytes = 0;
  for (const PlyProperty& p : element.properties) {
    if (encoding == PlyEncoding::kAscii) bytes += 2;
    else bytes += uint64_t(FieldTypeSize(p.is_list ? p.count_type : p.type));
  }
  return bytes;
}

// A list's length as stored (any numeric type): a whole number no larger than
// the bytes that could hold its items.
int64_t ListLength(double count, uint64_t limit, const std::string& path, const std::string& element) {
  if (!(count >= 0) || count > double(limit) || count != std::floor(count)) {
    throw Error(path + ": bad PLY list length " + std::to_string(count) + " in element '" + element + "'");
  }
  return int64_t(count);
}

}  // namespace

PointCloud ReadPly(const std::string& path) {
  if (!std::filesystem::is_regular_file(path)) throw Error(path + ": no such file");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(path + ": cannot open for reading");
  const PlyHeader header = ParseHeader(path, in);
  const auto vertex_it = std::find_if(header.elements.begin(), header.elements.end(),
                                      [](const PlyElement& e) { return e.name == "vertex"; });
  if (vertex_it == header.elements.end()) throw Error(path + ": PLY file has no vertex element");
  const PlyElement& vertex = *vertex_it;
  // The count is checked against the file before anything is allocated for it.
  std::error_code ec;
  const uint64_t file_size = std::filesystem::file_size(path, ec);
  const uint64_t body_bytes = file_size > header.body_offset ? file_size - header.body_offset : 0;
  // Every element up to the vertices is read row by row; a row of no
  // properties still counts a byte here, so a huge count of empty rows is
  // refused rather than looped over (ply_fuzz: 'element vertex 4000000000'
  // with its properties mangled allocated 96 GB).
  for (const PlyElement& element : header.elements) {
    const uint64_t row_bytes = std::max<uint64_t>(1, MinRowBytes(element, header.encoding));
    if (element.count > body_bytes / row_bytes) {
      throw Error(path + ": PLY data ends early (truncated file?): the header says " +
                  std::to_string(element.count) + " " + element.name + " rows of at least " +
                  std::to_string(row_bytes) + " bytes, " + std::to_string(body_bytes) + " bytes follow it");
    }
    if (&element == &vertex) break;
  }

  // Where each vertex property goes: -1 skipped, 0–2 x/y/z, 3+ field index + 3.
  PointCloud cloud;
  cloud.xyz.resize(vertex.count);
  std::vector<int> target(vertex.properties.size(), -1);
  bool has_axis[3] = {false, false, false};
  for (size_t k = 0; k < vertex.properties.size(); ++k) {
    const PlyProperty& p = vertex.properties[k];
    if (p.is_list) continue;
    if (p.name == "x" || p.name == "y" || p.name == "z") {
      target[k] = p.name[0] - 'x';
      has_axis[target[k]] = true;
      continue;
    }
    std::string name = p.name;
    if (name.rfind("scalar_", 0) == 0 && name.size() > 7) {
      const std::string bare = name.substr(7);
      const bool taken = std::any_of(vertex.properties.begin(), vertex.properties.end(),
                                     [&](const PlyProperty& q) { return q.name == bare; });
      if (!taken) name = bare;
    }
    if (cloud.HasField(name)) continue;  // a repeated property name: keep the first
    cloud.AddField(name, p.type);
    target[k] = 3 + int(cloud.fields().size()) - 1;
  }
  if (!has_axis[0] || !has_axis[1] || !has_axis[2]) {
    throw Error(path + ": PLY vertex element lacks an x, y or z property");
  }
  std::vector<double*> field_values;
  for (const PointField& f : cloud.fields()) field_values.push_back(cloud.FindField(f.name)->values.data());
  auto store = [&](size_t row, int where, double v) {
    if (where < 0) return;
    if (where < 3) cloud.xyz[row][where] = v;
    else field_values[size_t(where - 3)][row] = v;
  };

  if (header.encoding == PlyEncoding::kAscii) {
    std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    AsciiSource source(std::move(text), path);
    for (const PlyElement& element : header.elements) {
      const bool is_vertex = &element == &vertex;
      for (uint64_t row = 0; row < element.count; ++row) {
        for (size_t k = 0; k < element.properties.size(); ++k) {
          const PlyProperty& p = element.properties[k];
          double v = source.Next();
          if (p.type == FieldType::kFloat32) v = double(float(v));  // as a binary file would hold it
          if (p.is_list) {
            const int64_t items = ListLength(v, source.size(), path, element.name);
            for (int64_t item = 0; item < items; ++item) source.Next();
          } else if (is_vertex) {
            store(row, target[k], v);
          }
        }
      }
      if (is_vertex) break;  // later elements (faces) are not needed
    }
    return cloud;
  }

  const bool swap = header.encoding == PlyEncoding::kBinaryBigEndian;
  BinarySource source(in, path, body_bytes);
  for (const PlyElement& element : header.elements) {
    const bool is_vertex = &element == &vertex;
    for (uint64_t row = 0; row < element.count; ++row) {
      for (size_t k = 0; k < element.properties.size(); ++k) {
        const PlyProperty& p = element.properties[k];
        if (p.is_list) {
          const double count = LoadPly(p.count_type, source.Take(size_t(FieldTypeSize(p.count_type))), swap);
          source.Take(size_t(ListLength(count, body_bytes, path, element.name)) * size_t(FieldTypeSize(p.type)));
        } else {
          const char* bytes = source.Take(size_t(FieldTypeSize(p.type)));
          if (is_vertex) store(row, target[k], LoadPly(p.type, bytes, swap));
        }
      }
    }
    if (is_vertex) break;
  }
  return cloud;
}

void WritePly(const std::string& path, const PointCloud& cloud, PlyEncoding encoding) {
  cloud.CheckConsistent();
  const FieldType xyz_type = NeedsFloat64Coordinates(cloud) ? FieldType::kFloat64 : FieldType::kFloat32;
  std::string header = "ply\nformat ";
  header += encoding == PlyEncoding::kAscii                ? "ascii"
            : encoding == PlyEncoding::kBinaryLittleEndian ? "binary_little_endian"
                                                           : "binary_big_endian";
  header += " 1.0\ncomment written by forestinv\nelement vertex " + std::to_string(cloud.size()) + "\n";
  for (const char* axis : {"x", "y", "z"}) header += std::string("property ") + PlyTypeName(xyz_type) + " " + axis + "\n";
  for (const PointField& f : cloud.fields()) {
    if (f.name.empty() || std::any_of(f.name.begin(), f.name.end(), [](unsigned char c) { return std::isspace(c); })) {
      throw Error(path + ": field name '" + f.name + "' cannot be a PLY property name");
    }
    header += std::string("property ") + PlyTypeName(f.type) + " " + f.name + "\n";
  }
  header += "end_header\n";

  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  if (!out) throw Error(path + ": cannot open for writing");
  out << header;
  const size_t n = cloud.size();
  if (encoding == PlyEncoding::kAscii) {
    std::string text;
    char number[64];
    auto append = [&](FieldType type, double v) {
      // Shortest text that reads back to the same value of the stored type;
      // integers go through StoreValue so they are rounded and clamped as in binary files.
      std::to_chars_result r;
      if (type == FieldType::kFloat32) {
        r = std::to_chars(number, number + sizeof number, float(v));
      } else if (type == FieldType::kFloat64) {
        r = std::to_chars(number, number + sizeof number, v);
      } else {
        char stored[8];
        StoreValue(type, v, stored);
        r = std::to_chars(number, number + sizeof number, int64_t(LoadValue(type, stored)));
      }
      text.append(number, r.ptr);
    };
    for (size_t i = 0; i < n; ++i) {
      for (int a = 0; a < 3; ++a) {
        append(xyz_type, cloud.xyz[i][a]);
        text += ' ';
      }
      for (const PointField& f : cloud.fields()) {
        append(f.type, f.values[i]);
        text += ' ';
      }
      text.back() = '\n';
      if (text.size() > kBlockBytes) {
        out << text;
        text.clear();
      }
    }
    out << text;
  } else {
    const bool swap = encoding == PlyEncoding::kBinaryBigEndian;
    size_t row_bytes = 3 * size_t(FieldTypeSize(xyz_type));
    for (const PointField& f : cloud.fields()) row_bytes += size_t(FieldTypeSize(f.type));
    std::vector<char> block;
    block.reserve(kBlockBytes + row_bytes);
    auto put = [&](FieldType type, double v) {
      const size_t at = block.size();
      const int size = FieldTypeSize(type);
      block.resize(at + size_t(size));
      StoreValue(type, v, block.data() + at);
      if (swap) std::reverse(block.begin() + std::ptrdiff_t(at), block.end());
    };
    for (size_t i = 0; i < n; ++i) {
      for (int a = 0; a < 3; ++a) put(xyz_type, cloud.xyz[i][a]);
      for (const PointField& f : cloud.fields()) put(f.type, f.values[i]);
      if (block.size() >= kBlockBytes) {
        out.write(block.data(), std::streamsize(block.size()));
        block.clear();
      }
    }
    out.write(block.data(), std::streamsize(block.size()));
  }
  out.close();
  if (!out) throw Error(path + ": write failed (disk full or removed?)");
}

}  // namespace forestinv::io
