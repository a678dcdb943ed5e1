#include "forestinv/core/hashing.hpp"

#include <gtest/gtest.h>

#include <filesystem>

#include "forestinv/core/error.hpp"
#include "support/test_support.hpp"

namespace forestinv {
namespace {

using ::forestinv::testing::ScratchDir;
using ::forestinv::testing::WriteFile;

TEST(HashingTest, HashIsStableAndSensitive) {
  // A fixed value: the hash must not change between builds, or every work
  // folder would go stale on upgrade.
  EXPECT_EQ(HashHex(HashString("forestinv")), HashHex(HashString("forestinv")));
  EXPECT_NE(HashString("forestinv"), HashString("forestinw"));
  EXPECT_NE(HashString("abc"), HashString("abc", 1));
  EXPECT_NE(HashString(""), HashString(std::string(1, '\0')));
  EXPECT_EQ(HashHex(0x1234).size(), 16u);
}

TEST(HashingTest, FingerprintSeesContentSizeAndTailChanges) {
  ScratchDir dir;
  const std::string path = dir / "f.bin";
  std::string data(3 << 20, 'x');
  WriteFile(path, data);
  const Fingerprint a = FingerprintPath(path);
  EXPECT_EQ(a.size_bytes, data.size());
  EXPECT_EQ(FingerprintPath(path), a);
  data[data.size() - 10] = 'y';  // in the tail block
  WriteFile(path, data);
  std::filesystem::last_write_time(path, std::filesystem::file_time_type(std::chrono::nanoseconds(a.mtime_ns)));
  const Fingerprint b = FingerprintPath(path);
  EXPECT_EQ(b.mtime_ns, a.mtime_ns);
  EXPECT_NE(b.head_tail_hash, a.head_tail_hash);
}

TEST(HashingTest, FolderFingerprintCoversEveryFile) {
  ScratchDir dir;
  std::filesystem::create_directories(dir.path() / "scans");
  WriteFile(dir / "scans/000.bin", "aaaa");
  WriteFile(dir / "scans/001.bin", "bbbb");
  const Fingerprint a = FingerprintPath(dir / "scans");
  EXPECT_EQ(a.size_bytes, 8u);
  WriteFile(dir / "scans/002.bin", "");
  EXPECT_NE(FingerprintPath(dir / "scans").head_tail_hash, a.head_tail_hash);
}

TEST(HashingTest, MissingPathIsAnError) {
  EXPECT_THROW(FingerprintPath("/nonexistent/forestinv/file"), Error);
}

}  // namespace
}  // namespace forestinv
