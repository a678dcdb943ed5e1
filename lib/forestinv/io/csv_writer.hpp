#pragma once
// CSV for spreadsheets: UTF-8, dot decimals whatever the locale (fmt never
// uses the C locale), RFC 4180 quoting, and an optional ';' separator for
// locales whose spreadsheets expect it.
#include <fstream>
#include <string>
#include <vector>

namespace forestinv::io {

class CsvWriter {
 public:
  // Throws Error naming the path when it cannot be opened.
  CsvWriter(const std::string& path, const std::vector<std::string>& header, char separator = ',');
  CsvWriter& Add(const std::string& text);
  CsvWriter& Add(const char* text) { return Add(std::string(text)); }
  CsvWriter& Add(int64_t value);
  CsvWriter& Add(int value) { return Add(static_cast<int64_t>(value)); }
  CsvWriter& Add(size_t value) { return Add(static_cast<int64_t>(value)); }
  // `decimals` digits after the point; NaN is written as an empty cell.
  CsvWriter& Add(double value, int decimals);
  CsvWriter& Add(bool value) { return Add(std::string(value ? "true" : "false")); }
  // Ends the row; throws Error when the row has the wrong number of cells.
  void EndRow();
  // Flushes and checks the stream; throws Error on a failed write.
  void Close();

 private:
  void Cell(const std::string& text);
  std::string path_;
  std::ofstream out_;
  char separator_;
  size_t columns_, cells_in_row_ = 0;
  std::string row_;
};

}  // namespace forestinv::io
