#include "forestinv/io/scan_stamps.hpp"

#include <gtest/gtest.h>

#include <filesystem>

#include "io/scan_folder_fixtures.hpp"
#include "support/test_support.hpp"

namespace forestinv::io {
namespace {

using forestinv::testing::ScratchDir;
using forestinv::testing::WriteFile;
using scan_folder_test::Contains;
using scan_folder_test::MakeKittiFolder;
using scan_folder_test::OpenError;
using scan_folder_test::Options;
using scan_folder_test::ReadAll;
using scan_folder_test::ReadError;
using scan_folder_test::WriteKitti;

TEST(ScanFolder, StampErrorsNameTheFileAndLine) {
  ScratchDir dir;
  MakeKittiFolder(dir);
  WriteFile(dir / "times.txt", "0.0\n\n0.2\n0.1\n");
  EXPECT_EQ(ReadError(dir.path().string()),
            dir / "times.txt" + " line 4: scan 000002.bin at 0.100000000 s is before the previous scan at "
                                "0.200000000 s (timestamps going backwards)");
  WriteFile(dir / "times.txt", "0.0\n0.1\n");
  EXPECT_EQ(OpenError(dir.path().string()), dir / "times.txt" + ": 2 stamps for 3 scans");
  WriteFile(dir / "times.txt", "0.0\n0.1\nabc\n");
  EXPECT_EQ(OpenError(dir.path().string()), dir / "times.txt" + " line 3: cannot read stamp 'abc'");
  WriteFile(dir / "times.txt", "0.0\n000001.bin 0.1\n0.2\n");
  EXPECT_TRUE(Contains(OpenError(dir.path().string()), "times.txt line 2: expected one stamp"));
}

TEST(ScanFolder, TwoColumnStampsAreMatchedByName) {
  ScratchDir dir;
  MakeKittiFolder(dir);
  std::filesystem::remove(dir / "times.txt");
  WriteFile(dir / "timestamps.txt",
            "000002.bin 1650000000300000000\n000000 1650000000.100000001\n000001.bin 1650000000.2\n");
  auto reader = OpenScanFolder(dir.path().string(), Options());
  const auto all = ReadAll(*reader);
  ASSERT_EQ(all.size(), 3u);
  EXPECT_EQ(all[0].stamp_ns, 1'650'000'000'100'000'001);  // exact: not through a double
  EXPECT_EQ(all[1].stamp_ns, 1'650'000'000'200'000'000);
  EXPECT_EQ(all[2].stamp_ns, 1'650'000'000'300'000'000);

  WriteFile(dir / "timestamps.txt", "000000.bin 1\n000001.bin 2\n");
  EXPECT_EQ(OpenError(dir.path().string()), dir / "timestamps.txt" + ": no stamp for scan 000002.bin");
  WriteFile(dir / "timestamps.txt", "000000.bin 1\n000001.bin 2\n000002.bin 3\n000003.bin 4\n");
  EXPECT_EQ(OpenError(dir.path().string()),
            dir / "timestamps.txt" + " line 4: no scan named '000003.bin' in " + dir.path().string());
}

TEST(ScanFolder, NamesAreStampsOnlyWhenTheyLookLikeStamps) {
  ScratchDir dir;
  WriteKitti(dir / "1650000000.250.bin", {{1, 0, 0, 0}});
  WriteKitti(dir / "1650000000.350.bin", {{2, 0, 0, 0}});
  auto reader = OpenScanFolder(dir.path().string(), Options());
  const auto all = ReadAll(*reader);
  ASSERT_EQ(all.size(), 2u);
  EXPECT_EQ(all[1].stamp_ns, 1'650'000'000'350'000'000);

  ScratchDir kitti;
  WriteKitti(kitti / "000000.bin", {{1, 0, 0, 0}});
  EXPECT_EQ(OpenError(kitti.path().string()),
            kitti.path().string() + ": no times.txt or timestamps.txt, and the scan names are not stamps (000000.bin)");
}


TEST(ScanStamps, TextBecomesExactNanoseconds) {
  int64_t ns = 0;
  ASSERT_TRUE(ParseSecondsNs("1650000000.123456789", &ns));
  EXPECT_EQ(ns, 1'650'000'000'123'456'789);  // a double would be off by ~100 ns
  ASSERT_TRUE(ParseSecondsNs("1.037359e-01", &ns));
  EXPECT_EQ(ns, 103'735'900);
  ASSERT_TRUE(ParseSecondsNs("-1.5", &ns));
  EXPECT_EQ(ns, -1'500'000'000);
  ASSERT_TRUE(ParseSecondsNs(".25", &ns));
  EXPECT_EQ(ns, 250'000'000);
  ASSERT_TRUE(ParseSecondsNs("0.0000000015", &ns));
  EXPECT_EQ(ns, 2);  // rounded to the nearest nanosecond
  for (const char* bad : {"", ".", "abc", "1.2.3", "1,5", "12345678901.0", "1e99"}) {
    EXPECT_FALSE(ParseSecondsNs(bad, &ns)) << bad;
  }
  // Integers of 13 to 19 digits are nanoseconds; shorter ones are seconds.
  ASSERT_TRUE(ParseStampNs("1650000000300000000", &ns));
  EXPECT_EQ(ns, 1'650'000'000'300'000'000);
  ASSERT_TRUE(ParseStampNs("1650000000", &ns));
  EXPECT_EQ(ns, 1'650'000'000'000'000'000);
  ASSERT_TRUE(ParseStampNs("12", &ns));
  EXPECT_EQ(ns, 12'000'000'000);
}

}  // namespace
}  // namespace forestinv::io
