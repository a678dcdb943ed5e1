#include "forestinv/io/csv_reader.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "forestinv/core/error.hpp"
#include "forestinv/io/csv_writer.hpp"
#include "support/test_support.hpp"

namespace forestinv::io {
namespace {

using ::forestinv::testing::ScratchDir;
using ::forestinv::testing::WriteFile;

// The message of the Error that `f` throws, or "" when it throws none.
template <typename F>
std::string ErrorOf(F f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

TEST(CsvReaderTest, QuotedCellsKeepSeparatorsQuotesAndLineBreaks) {
  const CsvTable t = CsvTable::Parse(
      "tree_id, species ,note\n"
      "1,\"birch, silver\",\"said \"\"ok\"\"\"\n"
      "\n"
      "2,pine,\"two\nlines\"\n"
      "3,  spruce  ,\n",
      "t.csv");
  EXPECT_EQ(t.Separator(), ',');
  EXPECT_EQ(t.Header(), (std::vector<std::string>{"tree_id", "species", "note"}));
  ASSERT_EQ(t.NumRows(), 3u);
  EXPECT_EQ(t.Strings("species"), (std::vector<std::string>{"birch, silver", "pine", "spruce"}));
  EXPECT_EQ(t.Strings("note"), (std::vector<std::string>{"said \"ok\"", "two\nlines", ""}));
  EXPECT_EQ(t.LineOf(0), 2);
  EXPECT_EQ(t.LineOf(1), 4);  // after the blank line
  EXPECT_EQ(t.LineOf(2), 6);  // after the two-line cell
  EXPECT_EQ(t.Integers("tree_id"), (std::vector<int64_t>{1, 2, 3}));
}

TEST(CsvReaderTest, SemicolonFilesWithDecimalCommasBomAndCrlf) {
  const CsvTable t = CsvTable::Parse("\xEF\xBB\xBFtree_id;dbh_cm;x_m\r\n7;23,4;-1.5\r\n8;;1e2\r\n", "s.csv");
  EXPECT_EQ(t.Separator(), ';');
  EXPECT_EQ(t.Header()[0], "tree_id");
  const std::vector<double> dbh = t.Doubles("dbh_cm");
  EXPECT_DOUBLE_EQ(dbh[0], 23.4);
  EXPECT_TRUE(std::isnan(dbh[1]));  // empty = no value
  EXPECT_EQ(t.Doubles("x_m"), (std::vector<double>{-1.5, 100}));
  // A decimal comma is a number only in a ';' file.
  double v = 0;
  EXPECT_FALSE(ParseCsvNumber("23,4", false, &v));
  EXPECT_TRUE(ParseCsvNumber("+2.5", false, &v));
  EXPECT_DOUBLE_EQ(v, 2.5);
  EXPECT_TRUE(ParseCsvNumber("nan", false, &v));
  EXPECT_TRUE(std::isnan(v));
  EXPECT_FALSE(ParseCsvNumber("12abc", false, &v));
  EXPECT_FALSE(ParseCsvNumber("", false, &v));
}

TEST(CsvReaderTest, ErrorsNameFileLineAndColumn) {
  EXPECT_EQ(ErrorOf([] { CsvTable::Parse("a,b\n1,2\n3\n", "f.csv"); }), "f.csv:3: 1 cells, the header has 2");
  EXPECT_EQ(ErrorOf([] { CsvTable::Parse("a,b\n1,\"open\n2,3\n", "f.csv"); }),
            "f.csv:2: quoted cell never closed");
  EXPECT_EQ(ErrorOf([] { CsvTable::Parse("a,b\n\"x\"y,2\n", "f.csv"); }),
            "f.csv:2: column 1: text after a closing quote");
  EXPECT_EQ(ErrorOf([] { CsvTable::Parse("a,a\n", "f.csv"); }), "f.csv:1: column 'a' twice");
  EXPECT_EQ(ErrorOf([] { CsvTable::Parse("\n\n", "f.csv"); }),
            "f.csv: empty file, expected a CSV header row");
  const CsvTable t = CsvTable::Parse("tree_id,dbh_cm\n1,20\n2,twenty\n2.5,\n", "f.csv");
  EXPECT_EQ(ErrorOf([&] { t.Doubles("dbh_cm"); }), "f.csv:3: column 'dbh_cm': 'twenty' is not a number");
  EXPECT_EQ(ErrorOf([&] { t.Integers("tree_id"); }),
            "f.csv:4: column 'tree_id': '2.5' is not a whole number");
  EXPECT_EQ(ErrorOf([&] { t.Doubles("height_m"); }),
            "f.csv: no column 'height_m' (columns: tree_id, dbh_cm)");
  EXPECT_EQ(t.DoublesOr("height_m", 3.0), std::vector<double>(3, 3.0));
  EXPECT_EQ(ErrorOf([] { CsvTable::Read("/nonexistent/trees.csv"); }),
            "/nonexistent/trees.csv: no such file");
}

TEST(CsvReaderTest, ReadsWhatCsvWriterWritesInBothVariants) {
  ScratchDir dir;
  const std::vector<std::string> header = {"tree_id",          "x_m",      "y_m",           "z_base_m",
                                           "dbh_cm",           "height_m", "basal_area_m2", "fit_rmse_cm",
                                           "arc_coverage_deg", "n_points", "quality",       "quality_reason"};
  for (char sep : {',', ';'}) {
    const std::string path = dir / (sep == ',' ? "trees.csv" : "trees_semicolon.csv");
    {
      CsvWriter w(path, header, sep);
      w.Add(1).Add(3.25, 3).Add(-4.5, 3).Add(101.2, 3).Add(23.41, 2).Add(18.5, 2).Add(0.043, 4).Add(0.3, 2);
      w.Add(210.0, 1).Add(512).Add("ok").Add("rmse 0.3 cm; arc 210°, 5 slices");
      w.EndRow();
      w.Add(2).Add(7.0, 3).Add(1.0, 3).Add(100.9, 3).Add(std::nan(""), 2).Add(std::nan(""), 2);
      w.Add(std::nan(""), 4).Add(std::nan(""), 2).Add(0.0, 1).Add(12).Add("few_points").Add("12 points < 50");
      w.EndRow();
      w.Close();
    }
    const CsvTable t = CsvTable::Read(path);
    EXPECT_EQ(t.Separator(), sep);
    EXPECT_EQ(t.Header(), header);
    ASSERT_EQ(t.NumRows(), 2u);
    EXPECT_DOUBLE_EQ(t.Doubles("dbh_cm")[0], 23.41);
    EXPECT_TRUE(std::isnan(t.Doubles("dbh_cm")[1]));
    EXPECT_EQ(t.Integers("n_points"), (std::vector<int64_t>{512, 12}));
    EXPECT_EQ(t.Strings("quality_reason")[0], "rmse 0.3 cm; arc 210°, 5 slices");
    EXPECT_EQ(t.Strings("quality")[1], "few_points");
  }
}

TEST(CsvReaderTest, ReadsTheSimulatorTruthHeader) {
  ScratchDir dir;
  const std::string path = dir / "truth.csv";
  WriteFile(path,
            "tree_id,x_m,y_m,z_base_m,dbh_cm,height_m,lean_deg,forked,visible_fraction,bh_x_m,bh_y_m,bh_z_m\n"
            "3,1.5000,-2.2500,0.1000,31.250,22.100,2.000,0,0.640,1.5200,-2.2400,1.4000\n");
  const CsvTable t = CsvTable::Read(path);
  EXPECT_DOUBLE_EQ(t.Doubles("dbh_cm")[0], 31.25);
  EXPECT_DOUBLE_EQ(t.Doubles("visible_fraction")[0], 0.64);
  EXPECT_EQ(t.Integers("forked")[0], 0);
}

}  // namespace
}  // namespace forestinv::io
