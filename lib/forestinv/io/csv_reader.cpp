#include "forestinv/io/csv_reader.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <fstream>
#include <sstream>

#include "forestinv/core/error.hpp"

namespace forestinv::io {
namespace {

bool IsBlank(char c) { return c == ' ' || c == '\t'; }

std::string Trimmed(const std::string& s) {
  size_t b = 0, e = s.size();
  while (b < e && IsBlank(s[b])) ++b;
  while (e > b && IsBlank(s[e - 1])) --e;
  return s.substr(b, e - b);
}

char DetectSeparator(const std::string& text) {
  int commas = 0, semicolons = 0;
  bool quoted = false;
  for (char c : text) {
    if (c == '"') quoted = !quoted;
    if (quoted) continue;
    if (c == '\n') break;
    commas += c == ',';
    semicolons += c == ';';
  }
  return semicolons > commas ? ';' : ',';
}

struct Record {
  int line = 0;
  std::vector<std::string> cells;
};

// RFC 4180 records. A quoted cell keeps everything between its quotes (with
// "" for a quote); an unquoted cell is trimmed of spaces and tabs, so a
// hand-written "tree_id, x_m" header reads as the names it means.
std::vector<Record> SplitRecords(const std::string& text, char sep, const std::string& name) {
  std::vector<Record> records;
  size_t i = text.compare(0, 3, "\xEF\xBB\xBF") == 0 ? 3 : 0;
  int line = 1;
  while (i < text.size()) {
    Record rec;
    rec.line = line;
    bool end_of_record = false;
    while (!end_of_record) {
      std::string cell;
      size_t k = i;
      while (k < text.size() && IsBlank(text[k])) ++k;
      if (k < text.size() && text[k] == '"') {
        const int start_line = line;
        ++k;
        for (;;) {
          if (k >= text.size()) {
            throw Error(name + ":" + std::to_string(start_line) + ": quoted cell never closed");
          }
          if (text[k] == '"') {
            if (k + 1 < text.size() && text[k + 1] == '"') {
              cell += '"';
              k += 2;
              continue;
            }
            ++k;
            break;
          }
          if (text[k] == '\n') ++line;
          cell += text[k++];
        }
        while (k < text.size() && (IsBlank(text[k]) || text[k] == '\r')) ++k;
        if (k < text.size() && text[k] != sep && text[k] != '\n') {
          throw Error(name + ":" + std::to_string(line) + ": column " + std::to_string(rec.cells.size() + 1) +
                      ": text after a closing quote");
        }
      } else {
        k = i;
        while (k < text.size() && text[k] != sep && text[k] != '\n') cell += text[k++];
        if (!cell.empty() && cell.back() == '\r') cell.pop_back();
        cell = Trimmed(cell);
      }
      rec.cells.push_back(std::move(cell));
      if (k >= text.size() || text[k] == '\n') {
        end_of_record = true;
        if (k < text.size()) ++line;
      }
      i = k + 1;
    }
    const bool blank = rec.cells.size() == 1 && rec.cells[0].empty();
    if (!blank) records.push_back(std::move(rec));
  }
  return records;
}

}  // namespace

bool ParseCsvNumber(const std::string& cell, bool decimal_comma, double* value) {
  std::string s = cell;
  if (decimal_comma && s.find(',') != std::string::npos && s.find('.') == std::string::npos) {
    std::replace(s.begin(), s.end(), ',', '.');
  }
  const char* begin = s.data();
  const char* end = s.data() + s.size();
  if (begin != end && *begin == '+') ++begin;
  if (begin == end) return false;
  const auto [ptr, ec] = std::from_chars(begin, end, *value);
  return ec == std::errc() && ptr == end;
}

CsvTable CsvTable::Read(const std::string& path, char separator) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(path + ": no such file");
  std::ostringstream ss;
  ss << in.rdbuf();
  if (in.bad()) throw Error(path + ": read failed");
  return Parse(ss.str(), path, separator);
}

CsvTable CsvTable::Parse(const std::string& text, const std::string& name, char separator) {
  CsvTable t;
  t.name_ = name;
  t.separator_ = separator != 0 ? separator : DetectSeparator(text);
  std::vector<Record> records = SplitRecords(text, t.separator_, name);
  if (records.empty()) throw Error(name + ": empty file, expected a CSV header row");
  t.header_ = std::move(records[0].cells);
  for (size_t c = 0; c < t.header_.size(); ++c) {
    if (t.header_[c].empty()) {
      throw Error(name + ":" + std::to_string(records[0].line) + ": column " + std::to_string(c + 1) +
                  " has no name");
    }
    if (std::find(t.header_.begin(), t.header_.begin() + c, t.header_[c]) != t.header_.begin() + c) {
      throw Error(name + ":" + std::to_string(records[0].line) + ": column '" + t.header_[c] + "' twice");
    }
  }
  for (size_t r = 1; r < records.size(); ++r) {
    if (records[r].cells.size() != t.header_.size()) {
      throw Error(name + ":" + std::to_string(records[r].line) + ": " +
                  std::to_string(records[r].cells.size()) + " cells, the header has " +
                  std::to_string(t.header_.size()));
    }
    t.lines_.push_back(records[r].line);
    t.rows_.push_back(std::move(records[r].cells));
  }
  return t;
}

bool CsvTable::HasColumn(const std::string& column) const {
  return std::find(header_.begin(), header_.end(), column) != header_.end();
}

size_t CsvTable::ColumnIndex(const std::string& column) const {
  const auto it = std::find(header_.begin(), header_.end(), column);
  if (it != header_.end()) return static_cast<size_t>(it - header_.begin());
  std::string names;
  for (const auto& h : header_) names += (names.empty() ? "" : ", ") + h;
  throw Error(name_ + ": no column '" + column + "' (columns: " + names + ")");
}

std::vector<std::string> CsvTable::Strings(const std::string& column) const {
  const size_t c = ColumnIndex(column);
  std::vector<std::string> out;
  out.reserve(rows_.size());
  for (const auto& row : rows_) out.push_back(row[c]);
  return out;
}

std::vector<double> CsvTable::Doubles(const std::string& column) const {
  const size_t c = ColumnIndex(column);
  std::vector<double> out(rows_.size());
  for (size_t r = 0; r < rows_.size(); ++r) {
    const std::string& cell = rows_[r][c];
    if (cell.empty()) {
      out[r] = std::nan("");
    } else if (!ParseCsvNumber(cell, separator_ == ';', &out[r])) {
      throw Error(name_ + ":" + std::to_string(lines_[r]) + ": column '" + column + "': '" + cell +
                  "' is not a number");
    }
  }
  return out;
}

std::vector<int64_t> CsvTable::Integers(const std::string& column) const {
  const size_t c = ColumnIndex(column);
  std::vector<int64_t> out(rows_.size());
  for (size_t r = 0; r < rows_.size(); ++r) {
    double v = 0;
    const std::string& cell = rows_[r][c];
    if (!ParseCsvNumber(cell, separator_ == ';', &v) || !std::isfinite(v) || v != std::floor(v) ||
        std::abs(v) > 9.0e15) {
      throw Error(name_ + ":" + std::to_string(lines_[r]) + ": column '" + column + "': '" + cell +
                  "' is not a whole number");
    }
    out[r] = static_cast<int64_t>(v);
  }
  return out;
}

std::vector<double> CsvTable::DoublesOr(const std::string& column, double fallback) const {
  return HasColumn(column) ? Doubles(column) : std::vector<double>(rows_.size(), fallback);
}

}  // namespace forestinv::io
