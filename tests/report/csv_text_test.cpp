// CSV text: RFC 4180 quoting, fixed decimals, empty cells for unknown values,
// and the ';' + decimal-comma variant.
#include "forestinv/report/csv_text.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "forestinv/core/error.hpp"

namespace forestinv::report {
namespace {

TEST(CsvTextTest, QuotesOnlyCellsThatNeedIt) {
  CsvText csv({"a", "b", "c", "d"}, false);
  csv.Add("plain").Add("has,comma").Add("say \"hi\"").Add("two\nlines");
  csv.EndRow();
  EXPECT_EQ(csv.Text(), "a,b,c,d\nplain,\"has,comma\",\"say \"\"hi\"\"\",\"two\nlines\"\n");
}

TEST(CsvTextTest, NumbersHaveFixedDecimalsAndUnknownIsEmpty) {
  CsvText csv({"i", "x", "nan", "inf", "neg_zero"}, false);
  csv.Add(-42).Add(3.14159, 2).Add(NAN, 3).Add(INFINITY, 1).Add(-0.0004, 3);
  csv.EndRow();
  // -0.0004 at 3 decimals is zero, written without a sign.
  EXPECT_EQ(csv.Text(), "i,x,nan,inf,neg_zero\n-42,3.14,,,0.000\n");
}

TEST(CsvTextTest, DecimalCommaUsesSemicolons) {
  CsvText csv({"x", "note"}, true);
  csv.Add(-1234.5, 2).Add("a,b;c");
  csv.EndRow();
  // The comma needs no quotes with ';' separators; the semicolon does.
  EXPECT_EQ(csv.Text(), "x;note\n-1234,50;\"a,b;c\"\n");
}

TEST(CsvTextTest, WrongCellCountThrows) {
  CsvText csv({"a", "b"}, false);
  csv.Add(1);
  EXPECT_THROW(csv.Text(), Error);
  EXPECT_THROW(csv.EndRow(), Error);
}

TEST(CsvTextTest, FormatFixedRounds) {
  EXPECT_EQ(FormatFixed(2.675, 1, false), "2.7");
  EXPECT_EQ(FormatFixed(0.125, 3, true), "0,125");
  EXPECT_EQ(FormatFixed(-3.0, 0, false), "-3");
  EXPECT_EQ(FormatFixed(-0.0, 2, false), "0.00");
  EXPECT_EQ(FormatFixed(NAN, 2, false), "");
}

}  // namespace
}  // namespace forestinv::report
