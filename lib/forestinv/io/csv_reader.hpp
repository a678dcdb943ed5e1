#pragma once
// CSV tables read by column name: the inventory's trees.csv, the simulator's
// truth trees.csv, and spreadsheets re-saved from them. RFC 4180 quoting
// (separators, doubled quotes and line breaks inside quoted cells), a header
// row, ',' or ';' separators (detected from the header), CRLF line ends, a
// UTF-8 byte-order mark, blank lines skipped. Numbers are read with a dot
// whatever the locale; in a ';' file a decimal comma ("23,4") is read too,
// since that is why the variant exists. Errors name the file, the line and the
// column.
#include <cstdint>
#include <string>
#include <vector>

namespace forestinv::io {

class CsvTable {
 public:
  // separator 0 = detect: ';' when the header has more ';' than ',' outside
  // quotes, else ','. Throws Error naming the file when it cannot be opened,
  // has no header, repeats a column name, has a row of the wrong width or an
  // unterminated quote.
  static CsvTable Read(const std::string& path, char separator = 0);
  // The same from text in memory; `name` stands for the file in messages.
  static CsvTable Parse(const std::string& text, const std::string& name, char separator = 0);

  const std::string& Name() const { return name_; }
  char Separator() const { return separator_; }
  const std::vector<std::string>& Header() const { return header_; }
  size_t NumRows() const { return rows_.size(); }
  bool HasColumn(const std::string& column) const;
  // Throws Error "<file>: no column 'x' (columns: a, b, ...)".
  size_t ColumnIndex(const std::string& column) const;
  const std::string& Cell(size_t row, size_t column) const { return rows_[row][column]; }
  // The file line where a data row starts (1-based; the header is line 1 or later).
  int LineOf(size_t row) const { return lines_[row]; }

  std::vector<std::string> Strings(const std::string& column) const;
  // Empty cells are NaN; "nan", "inf" and "-inf" are accepted. Throws Error
  // "<file>:<line>: column 'x': 'abc' is not a number".
  std::vector<double> Doubles(const std::string& column) const;
  // Whole numbers ("12", also "12.0"); an empty or fractional cell throws.
  std::vector<int64_t> Integers(const std::string& column) const;
  // Doubles of an optional column: `fallback` in every row when it is absent.
  std::vector<double> DoublesOr(const std::string& column, double fallback) const;

 private:
  std::string name_;
  char separator_ = ',';
  std::vector<std::string> header_;
  std::vector<std::vector<std::string>> rows_;
  std::vector<int> lines_;
};

// Parses a number cell as CsvTable does (exposed for tests).
bool ParseCsvNumber(const std::string& cell, bool decimal_comma, double* value);

}  // namespace forestinv::io
