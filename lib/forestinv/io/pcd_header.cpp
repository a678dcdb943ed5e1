#include "forestinv/io/pcd_header.hpp"

#include <charconv>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include "forestinv/core/error.hpp"

namespace forestinv::io {
namespace {

// The header is a few hundred bytes; a file without a DATA line this far in is not a PCD.
constexpr size_t kMaxHeaderBytes = 1 << 20;
constexpr uint64_t kMaxValuesPerPoint = 4096;

// The words PCL's reader takes a header line for, by how it starts.
constexpr const char* kHeaderKeywords[] = {"VERSION", "FIELDS", "COLUMNS", "SIZE",   "TYPE", "COUNT",
                                           "WIDTH",   "HEIGHT", "VIEWPOINT", "POINTS", "DATA"};

std::vector<std::string> Words(const std::string& line) {
  std::istringstream in(line);
  std::vector<std::string> words;
  for (std::string w; in >> w;) words.push_back(w);
  return words;
}

uint64_t Number(const std::string& path, const std::string& key, const std::string& text) {
  uint64_t v = 0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
  if (ec != std::errc() || end != text.data() + text.size()) {
    throw Error(path + ": bad PCD header: " + key + " '" + text + "' is not a whole number");
  }
  return v;
}

}  // namespace

PcdHeader ReadPcdHeader(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(path + ": cannot open for reading");
  PcdHeader h;
  std::error_code ec;
  h.file_size = std::filesystem::file_size(path, ec);
  auto bad = [&](const std::string& why) { return Error(path + ": bad PCD header: " + why); };
  std::vector<std::string> sizes, types, counts;
  bool have_points = false, have_width = false;
  std::set<std::string> keywords;
  std::string line;
  uint64_t read = 0;
  while (h.data.empty()) {
    if (!std::getline(in, line) || read > kMaxHeaderBytes) {
      throw Error(path + ": not a PCD file (" +
                  (h.file_size == 0 ? std::string("empty file") : std::string("no DATA line in its header")) + ")");
    }
    read += line.size() + 1;
    if (line.empty() || line[0] == '#') continue;
    // PCL's header parser crashes (SEGV, pcd_fuzz) on lines that read as
    // blank here: a vertical tab, a lone space. A header is printable ASCII
    // with words in it.
    for (const char ch : line) {
      const auto c = static_cast<unsigned char>(ch);
      if ((c < 0x20 && ch != '\t' && ch != '\r') || c >= 0x7f) {
        throw bad("byte " + std::to_string(int(c)) + " in a header line (not printable text)");
      }
    }
    if (line.find_first_not_of(" \t\r") == std::string::npos) throw bad("a header line of only white space");
    const std::vector<std::string> w = Words(line);
    if (w.empty()) continue;
    const std::vector<std::string> rest(w.begin() + 1, w.end());
    // PCL's reader replaces what a repeated line gave, and an empty FIELDS
    // line sent it astray (allocation-size-too-big, pcd_fuzz).
    if (!keywords.insert(w[0]).second) throw bad(w[0] + " line given twice");
    if (rest.empty()) throw bad(w[0] + " line without entries");
    if (w[0] == "FIELDS") {
      for (const auto& name : rest) h.fields.push_back({name});
    } else if (w[0] == "SIZE") {
      sizes = rest;
    } else if (w[0] == "TYPE") {
      types = rest;
    } else if (w[0] == "COUNT") {
      counts = rest;
    } else if (w[0] == "WIDTH" || w[0] == "HEIGHT" || w[0] == "POINTS") {
      if (rest.size() != 1) throw bad(w[0] + " needs one number");
      const uint64_t v = Number(path, w[0], rest[0]);
      if (w[0] == "WIDTH") h.width = v, have_width = true;
      else if (w[0] == "HEIGHT") h.height = v;
      else h.points = v, have_points = true;
    } else if (w[0] == "DATA") {
      if (rest.size() != 1 || (rest[0] != "ascii" && rest[0] != "binary" && rest[0] != "binary_compressed")) {
        throw bad("DATA must be ascii, binary or binary_compressed");
      }
      h.data = rest[0];
    } else if (w[0] != "VERSION" && w[0] != "VIEWPOINT") {
      throw bad("unknown line '" + w[0] + "'");
    }
  }
  h.data_start = read;
  if (h.data == "ascii") {
    // PCL goes on reading header lines past DATA (blank lines and comments
    // skipped) while they start with a keyword, and crashes on some: a lone
    // FIELDS (SEGV), DATA without its word (std::out_of_range, pcd_fuzz).
    // ASCII data starts with a number.
    std::string first;
    while (std::getline(in, first) && (first.empty() || first[0] == '#')) {
    }
    const std::vector<std::string> w = Words(first);
    for (const char* keyword : kHeaderKeywords) {
      if (!w.empty() && w[0].rfind(keyword, 0) == 0) {
        throw bad("the first data line after DATA starts with '" + w[0] + "', a header keyword");
      }
    }
  }
  if (h.fields.empty()) throw bad("no FIELDS");
  if (sizes.size() != h.fields.size() || types.size() != h.fields.size() ||
      (!counts.empty() && counts.size() != h.fields.size())) {
    throw bad(std::to_string(h.fields.size()) + " FIELDS but " + std::to_string(sizes.size()) + " SIZE, " +
              std::to_string(types.size()) + " TYPE and " + std::to_string(counts.size()) + " COUNT entries");
  }
  if (!have_width) throw bad("no WIDTH");
  if (!have_points) h.points = h.width * h.height;  // PCL's v0.6 files have no POINTS
  if (h.height == 0 || h.width > h.points / std::max<uint64_t>(1, h.height) || h.width * h.height != h.points) {
    throw bad("POINTS " + std::to_string(h.points) + " is not WIDTH " + std::to_string(h.width) + " x HEIGHT " +
              std::to_string(h.height));
  }
  uint64_t values = 0;
  for (size_t k = 0; k < h.fields.size(); ++k) {
    PcdHeaderField& f = h.fields[k];
    const uint64_t size = Number(path, "SIZE", sizes[k]);
    const uint64_t count = counts.empty() ? 1 : Number(path, "COUNT", counts[k]);
    if (types[k].size() != 1 || std::strchr("FUI", types[k][0]) == nullptr) throw bad("TYPE '" + types[k] + "'");
    f.type = types[k][0];
    if (size != 1 && size != 2 && size != 4 && size != 8) throw bad("SIZE " + sizes[k] + " of " + f.name);
    if (f.type == 'F' && size < 4) throw bad("float field " + f.name + " of " + sizes[k] + " bytes");
    if (count < 1 || count > kMaxHeaderBytes) throw bad("COUNT " + std::to_string(count) + " of " + f.name);
    f.size = int(size);
    f.count = int(count);
    f.offset = h.stride;
    h.stride += size * count;
    values += count;
  }
  // Each value becomes a field of the cloud (PCL's largest descriptors have
  // about 1300); a COUNT of a million made that a hang (pcd_fuzz).
  if (values > kMaxValuesPerPoint) {
    throw bad(std::to_string(values) + " values per point (FIELDS x COUNT), more than " +
              std::to_string(kMaxValuesPerPoint));
  }
  // Divided, not multiplied: a damaged POINTS must not wrap around to a size that fits.
  const uint64_t data_bytes = h.file_size > h.data_start ? h.file_size - h.data_start : 0;
  uint64_t per_point = h.stride;  // binary
  if (h.data == "ascii") {
    per_point = 0;
    for (const auto& f : h.fields) per_point += 2 * uint64_t(f.count);  // a digit and a separator
    per_point = per_point > 0 ? per_point - 1 : 0;
  } else if (h.data == "binary_compressed") {
    // Two uint32 sizes, then LZF data that decompresses to exactly the points.
    char sizes_bytes[8];
    in.read(sizes_bytes, 8);
    if (!in || data_bytes < 8) throw Error(path + ": truncated PCD: no compressed sizes after the header");
    uint32_t compressed = 0, uncompressed = 0;
    std::memcpy(&compressed, sizes_bytes, 4);
    std::memcpy(&uncompressed, sizes_bytes + 4, 4);
    if (compressed > data_bytes - 8) {
      throw Error(path + ": truncated PCD: " + std::to_string(compressed) + " compressed bytes, the file has " +
                  std::to_string(data_bytes - 8));
    }
    if (h.points > UINT32_MAX / std::max<uint64_t>(1, h.stride) || uncompressed != h.points * h.stride) {
      throw bad(std::to_string(h.points) + " points of " + std::to_string(h.stride) +
                " bytes but the compressed data holds " + std::to_string(uncompressed));
    }
    return h;
  }
  if (per_point > 0 && h.points > data_bytes / per_point) {
    throw Error(path + ": truncated PCD: " + std::to_string(h.points) + " points of " + std::to_string(per_point) +
                " bytes do not fit in the " + std::to_string(data_bytes) + " bytes of data the file has");
  }
  return h;
}

}  // namespace forestinv::io
