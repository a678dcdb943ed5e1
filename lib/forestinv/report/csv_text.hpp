#pragma once
// CSV text for spreadsheets, built in memory (the report stage writes it):
// UTF-8, RFC 4180 quoting (a cell holding the separator, a quote or a line
// break is quoted, quotes doubled), '\n' line ends as io::CsvWriter writes,
// numbers with a fixed number of decimals whatever the C locale, and NaN or
// infinity as an empty cell. The locale variant separates cells with ';' and
// writes decimal commas ("12,5"), which spreadsheets set to German, French,
// etc. read as numbers.
#include <cstdint>
#include <string>
#include <vector>

namespace forestinv::report {

class CsvText {
 public:
  CsvText(const std::vector<std::string>& header, bool decimal_comma);
  CsvText& Add(const std::string& text);
  CsvText& Add(const char* text) { return Add(std::string(text)); }
  CsvText& Add(int64_t value);
  CsvText& Add(int value) { return Add(static_cast<int64_t>(value)); }
  // `decimals` digits after the decimal mark; not finite → empty cell.
  CsvText& Add(double value, int decimals);
  // Ends the row; throws Error when it has the wrong number of cells.
  void EndRow();
  // The text so far; throws Error when a row is unfinished.
  const std::string& Text() const;

 private:
  void Cell(const std::string& text);
  char separator_;
  bool decimal_comma_;
  size_t columns_, cells_in_row_ = 0;
  std::string text_;
};

// `value` with `decimals` digits after the mark ('.' or ','), "" when not
// finite, and never "-0.00" (a tiny negative rounds to "0.00").
std::string FormatFixed(double value, int decimals, bool decimal_comma);

}  // namespace forestinv::report
