#include "forestinv/report/csv_text.hpp"

#include <fmt/format.h>

#include <cmath>

#include "forestinv/core/error.hpp"

namespace forestinv::report {

std::string FormatFixed(double value, int decimals, bool decimal_comma) {
  if (!std::isfinite(value)) return "";
  std::string s = fmt::format("{:.{}f}", value, decimals);
  // "-0.00" reads as a negative number in a spreadsheet; it is zero.
  if (s[0] == '-' && s.find_first_not_of("-0.") == std::string::npos) s.erase(0, 1);
  if (decimal_comma) {
    for (char& c : s) {
      if (c == '.') c = ',';
    }
  }
  return s;
}

CsvText::CsvText(const std::vector<std::string>& header, bool decimal_comma)
    : separator_(decimal_comma ? ';' : ','), decimal_comma_(decimal_comma), columns_(header.size()) {
  for (const auto& h : header) Add(h);
  EndRow();
}

void CsvText::Cell(const std::string& text) {
  if (cells_in_row_ > 0) text_ += separator_;
  if (text.find_first_of(std::string("\"\r\n") + separator_) != std::string::npos) {
    text_ += '"';
    for (char c : text) {
      if (c == '"') text_ += '"';
      text_ += c;
    }
    text_ += '"';
  } else {
    text_ += text;
  }
  ++cells_in_row_;
}

CsvText& CsvText::Add(const std::string& text) {
  Cell(text);
  return *this;
}

CsvText& CsvText::Add(int64_t value) {
  Cell(fmt::format("{}", value));
  return *this;
}

CsvText& CsvText::Add(double value, int decimals) {
  Cell(FormatFixed(value, decimals, decimal_comma_));
  return *this;
}

void CsvText::EndRow() {
  if (cells_in_row_ != columns_) {
    throw Error("CSV row with " + std::to_string(cells_in_row_) + " cells for " + std::to_string(columns_) +
                " columns");
  }
  text_ += '\n';
  cells_in_row_ = 0;
}

const std::string& CsvText::Text() const {
  if (cells_in_row_ != 0) throw Error("CSV text read with an unfinished row");
  return text_;
}

}  // namespace forestinv::report
