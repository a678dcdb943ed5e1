#include "forestinv/io/csv_writer.hpp"

#include <gtest/gtest.h>

#include <clocale>
#include <cmath>

#include "forestinv/core/error.hpp"
#include "support/test_support.hpp"

namespace forestinv::io {
namespace {

using ::forestinv::testing::ReadFile;
using ::forestinv::testing::ScratchDir;

TEST(CsvWriterTest, WritesDotDecimalsQuotesAndEmptyNaN) {
  ScratchDir dir;
  {
    CsvWriter w(dir / "t.csv", {"tree_id", "species", "dbh_cm"});
    w.Add(1).Add("birch, silver").Add(23.456, 1);
    w.EndRow();
    w.Add(2).Add("say \"pine\"").Add(std::nan(""), 1);
    w.EndRow();
    w.Close();
  }
  EXPECT_EQ(ReadFile(dir / "t.csv"),
            "tree_id,species,dbh_cm\n1,\"birch, silver\",23.5\n2,\"say \"\"pine\"\"\",\n");
}

TEST(CsvWriterTest, SemicolonVariantAndWrongRowLength) {
  ScratchDir dir;
  CsvWriter w(dir / "s.csv", {"a", "b"}, ';');
  w.Add(1.5, 2).Add("x;y");
  w.EndRow();
  w.Close();
  EXPECT_EQ(ReadFile(dir / "s.csv"), "a;b\n1.50;\"x;y\"\n");
  CsvWriter bad(dir / "b.csv", {"a", "b"});
  bad.Add(1);
  EXPECT_THROW(bad.EndRow(), Error);
}

TEST(CsvWriterTest, UnwritablePathNamesIt) {
  try {
    CsvWriter w("/nonexistent/dir/t.csv", {"a"});
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/dir/t.csv"), std::string::npos);
  }
}

}  // namespace
}  // namespace forestinv::io
