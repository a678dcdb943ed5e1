#include "forestinv/io/scan_stamps.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>

#include "forestinv/core/error.hpp"

namespace forestinv::io {
namespace {

namespace fs = std::filesystem;

bool AllDigits(const std::string& s) {
  return std::all_of(s.begin(), s.end(), [](unsigned char c) { return std::isdigit(c); });
}

}  // namespace

// Seconds as text to nanoseconds. Plain decimals are converted digit by
// digit, since a double holds 1.7e9 s only to ~0.2 µs; scientific notation
// (KITTI's "1.037359e-01") goes through strtod.
bool ParseSecondsNs(const std::string& s, int64_t* ns) {
  if (s.empty()) return false;
  if (s.find_first_of("eE") != std::string::npos) {
    char* end = nullptr;
    const double v = std::strtod(s.c_str(), &end);
    if (end != s.c_str() + s.size() || !std::isfinite(v) || std::abs(v) > 9e9) return false;
    *ns = std::llround(v * 1e9);
    return true;
  }
  const bool negative = s[0] == '-';
  const size_t start = negative || s[0] == '+' ? 1 : 0;
  const size_t dot = s.find('.', start);
  const std::string whole = s.substr(start, dot == std::string::npos ? std::string::npos : dot - start);
  const std::string frac = dot == std::string::npos ? "" : s.substr(dot + 1);
  if ((whole.empty() && frac.empty()) || !AllDigits(whole) || !AllDigits(frac) || whole.size() > 10) return false;
  int64_t v = (whole.empty() ? 0 : std::stoll(whole)) * 1'000'000'000;
  if (!frac.empty()) {
    v += std::stoll((frac + "000000000").substr(0, 9));
    if (frac.size() > 9 && frac[9] >= '5') ++v;  // round to the nearest nanosecond
  }
  *ns = negative ? -v : v;
  return true;
}

// A stamp: seconds, or nanoseconds when it is an integer above 1e12 (no
// survey lasts 1e12 s, and no epoch stamp in seconds is that large).
bool ParseStampNs(const std::string& s, int64_t* ns) {
  if (AllDigits(s) && s.size() >= 13 && s.size() <= 19) {
    *ns = std::stoll(s);
    return true;
  }
  return ParseSecondsNs(s, ns);
}

// Fills the stamps from times.txt/timestamps.txt, or from the scan names.
void AssignStamps(const fs::path& root, const fs::path& scan_dir, std::vector<ScanEntry>& scans) {
  fs::path stamps_file;
  for (const fs::path& dir : {root, scan_dir}) {
    for (const char* name : {"times.txt", "timestamps.txt"}) {
      if (stamps_file.empty() && fs::is_regular_file(dir / name)) stamps_file = dir / name;
    }
  }
  if (stamps_file.empty()) {
    for (ScanEntry& s : scans) {
      const std::string stem = s.file.stem().string();
      const bool looks_like_stamp = stem.find('.') != std::string::npos || (AllDigits(stem) && stem.size() >= 16);
      if (!looks_like_stamp || !ParseStampNs(stem, &s.stamp_ns)) {
        throw Error(root.string() + ": no times.txt or timestamps.txt, and the scan names are not stamps (" +
                    s.file.filename().string() + ")");
      }
      s.origin = s.file.string();
    }
    return;
  }
  const std::string where = stamps_file.string();
  std::ifstream in(stamps_file);
  struct Row {
    std::string name;
    int64_t stamp_ns;
    int line;
  };
  std::vector<Row> rows;
  size_t columns = 0;
  std::string line;
  for (int number = 1; std::getline(in, line); ++number) {
    std::istringstream words(line);
    std::vector<std::string> tokens;
    for (std::string w; words >> w;) tokens.push_back(w);
    if (tokens.empty() || tokens[0][0] == '#') continue;
    if (columns == 0) columns = tokens.size();
    if (tokens.size() != columns || columns > 2) {
      throw Error(where + " line " + std::to_string(number) +
                  ": expected one stamp, or a scan name and a stamp, per line (as on the first line)");
    }
    Row row{columns == 2 ? tokens[0] : "", 0, number};
    if (!ParseStampNs(tokens.back(), &row.stamp_ns)) {
      throw Error(where + " line " + std::to_string(number) + ": cannot read stamp '" + tokens.back() + "'");
    }
    rows.push_back(row);
  }
  if (columns <= 1) {
    if (rows.size() != scans.size()) {
      throw Error(where + ": " + std::to_string(rows.size()) + " stamps for " + std::to_string(scans.size()) +
                  " scans");
    }
    for (size_t i = 0; i < scans.size(); ++i) {
      scans[i].stamp_ns = rows[i].stamp_ns;
      scans[i].origin = where + " line " + std::to_string(rows[i].line);
    }
    return;
  }
  std::vector<bool> used(rows.size(), false);
  for (ScanEntry& s : scans) {
    const auto it = std::find_if(rows.begin(), rows.end(), [&](const Row& r) {
      return r.name == s.file.filename().string() || r.name == s.file.stem().string();
    });
    if (it == rows.end()) throw Error(where + ": no stamp for scan " + s.file.filename().string());
    used[size_t(it - rows.begin())] = true;
    s.stamp_ns = it->stamp_ns;
    s.origin = where + " line " + std::to_string(it->line);
  }
  for (size_t r = 0; r < rows.size(); ++r) {
    if (!used[r]) {
      throw Error(where + " line " + std::to_string(rows[r].line) + ": no scan named '" + rows[r].name +
                  "' in " + scan_dir.string());
    }
  }
}

}  // namespace forestinv::io
