#include "forestinv/io/csv_writer.hpp"

#include <fmt/format.h>

#include <cmath>

#include "forestinv/core/error.hpp"

namespace forestinv::io {

CsvWriter::CsvWriter(const std::string& path, const std::vector<std::string>& header, char separator)
    : path_(path), out_(path, std::ios::binary | std::ios::trunc), separator_(separator), columns_(header.size()) {
  if (!out_) throw Error(path + ": cannot open for writing");
  for (const auto& h : header) Add(h);
  EndRow();
}

void CsvWriter::Cell(const std::string& text) {
  if (cells_in_row_ > 0) row_ += separator_;
  const bool quote = text.find_first_of(std::string("\"\r\n") + separator_) != std::string::npos;
  if (quote) {
    row_ += '"';
    for (char c : text) {
      if (c == '"') row_ += '"';
      row_ += c;
    }
    row_ += '"';
  } else {
    row_ += text;
  }
  ++cells_in_row_;
}

CsvWriter& CsvWriter::Add(const std::string& text) {
  Cell(text);
  return *this;
}

CsvWriter& CsvWriter::Add(int64_t value) {
  Cell(fmt::format("{}", value));
  return *this;
}

CsvWriter& CsvWriter::Add(double value, int decimals) {
  Cell(std::isfinite(value) ? fmt::format("{:.{}f}", value, decimals) : std::string());
  return *this;
}

void CsvWriter::EndRow() {
  if (cells_in_row_ != columns_) {
    throw Error(path_ + ": row with " + std::to_string(cells_in_row_) + " cells for " +
                std::to_string(columns_) + " columns");
  }
  row_ += '\n';
  out_ << row_;
  row_.clear();
  cells_in_row_ = 0;
}

void CsvWriter::Close() {
  out_.flush();
  if (!out_) throw Error(path_ + ": write failed (disk full?)");
  out_.close();
}

}  // namespace forestinv::io
