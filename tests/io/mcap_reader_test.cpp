// The MCAP reader against files from the MCAP writer: every compression, chunk
// sizes from one message per chunk to messages larger than a chunk, files
// without a summary or cut short (linear scan), and corrupt files (bad magic,
// unknown compression, chunk and summary CRC mismatches).
#include "forestinv/io/mcap_reader.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <functional>

#include "forestinv/core/error.hpp"
#include "forestinv/io/mcap_crc32.hpp"
#include "forestinv/io/mcap_writer.hpp"
#include "support/bag_writer.hpp"
#include "support/test_support.hpp"

namespace forestinv::io {
namespace {

using ::testing::AllOf;
using ::testing::HasSubstr;
using ::testing::StartsWith;
using testing::ScratchDir;

struct Written {
  uint16_t channel;
  uint64_t log_time_ns;
  std::vector<uint8_t> data;
};

// Message i on channel i % 3, of 1 to ~1,500 bytes of a pattern the index shows in.
std::vector<Written> MakeMessages(size_t n, size_t large_every = 0, size_t large_bytes = 0) {
  std::vector<Written> out;
  for (size_t i = 0; i < n; ++i) {
    const size_t size = large_every && i % large_every == 0 ? large_bytes : 1 + (i * 37) % 1500;
    std::vector<uint8_t> data(size);
    for (size_t k = 0; k < size; ++k) data[k] = uint8_t(i * 7 + k);
    out.push_back({uint16_t(i % 3), 1'000'000'000ull + i * 1'000'000ull, std::move(data)});
  }
  return out;
}

void WriteMcap(const std::string& path, const McapWriterOptions& options, const std::vector<Written>& messages) {
  McapWriter w(path, options);
  const uint16_t schema = w.AddSchema("test_msgs/msg/Blob", "ros2msg", "uint8[] data\n");
  for (int c = 0; c < 3; ++c) w.AddChannel(schema, "/topic" + std::to_string(c), "cdr", {{"k", "v"}});
  for (const auto& m : messages) w.Write(m.channel, m.log_time_ns, m.log_time_ns + 5, m.data.data(), m.data.size());
  w.Close();
}

// Reads every message back and checks it equals what was written, in order.
void ExpectSame(McapReader& r, const std::vector<Written>& written) {
  ASSERT_EQ(r.messages().size(), written.size());
  ASSERT_EQ(r.channels().size(), 3u);
  EXPECT_EQ(r.profile(), "ros2");
  for (const auto& c : r.channels()) {
    EXPECT_EQ(c.topic, "/topic" + std::to_string(c.id));
    EXPECT_EQ(c.message_encoding, "cdr");
    EXPECT_EQ(c.metadata.at("k"), "v");
    ASSERT_NE(r.FindSchema(c.schema_id), nullptr);
    EXPECT_EQ(r.FindSchema(c.schema_id)->name, "test_msgs/msg/Blob");
  }
  std::vector<uint32_t> sequence(3, 0);
  for (size_t i = 0; i < written.size(); ++i) {
    const McapMessageRef& ref = r.messages()[i];
    const McapReader::Message m = r.Read(ref);
    ASSERT_EQ(ref.channel_id, written[i].channel) << i;
    EXPECT_EQ(m.log_time_ns, written[i].log_time_ns);
    EXPECT_EQ(m.publish_time_ns, written[i].log_time_ns + 5);
    EXPECT_EQ(m.sequence, sequence[ref.channel_id]++);
    ASSERT_EQ(m.size, written[i].data.size()) << i;
    EXPECT_EQ(std::vector<uint8_t>(m.data, m.data + m.size), written[i].data) << i;
  }
}

using ::forestinv::testing::ErrorOf;

std::string ReadAllError(const std::string& path) {
  return ErrorOf([&] {
    McapReader r(path);
    for (const auto& ref : r.messages()) r.Read(ref);
  });
}

// Replaces every occurrence of `from` by `to` (same length) in the file, or only the last one.
void Patch(const std::string& path, const std::string& from, const std::string& to, bool last_only = false) {
  std::string bytes = testing::ReadFile(path);
  size_t n = 0;
  if (last_only) {
    const size_t at = bytes.rfind(from);
    ASSERT_NE(at, std::string::npos);
    bytes.replace(at, from.size(), to);
    n = 1;
  }
  for (size_t at = bytes.find(from); !last_only && at != std::string::npos; at = bytes.find(from, at + 1), ++n) {
    bytes.replace(at, from.size(), to);
  }
  ASSERT_GT(n, 0u);
  testing::WriteFile(path, bytes);
}

TEST(Crc32, MatchesTheStandardCheckValue) {
  const std::string s = "123456789";
  EXPECT_EQ(Crc32(reinterpret_cast<const uint8_t*>(s.data()), s.size()), 0xCBF43926u);
  // Continuing over two halves gives the same as one pass.
  const uint32_t half = Crc32(reinterpret_cast<const uint8_t*>(s.data()), 4);
  EXPECT_EQ(Crc32(reinterpret_cast<const uint8_t*>(s.data()) + 4, 5, half), 0xCBF43926u);
}

class McapCompressionTest : public ::testing::TestWithParam<std::string> {};

TEST_P(McapCompressionTest, RoundTripsThroughTheSummaryIndex) {
  ScratchDir dir;
  McapWriterOptions o;
  o.compression = GetParam();
  o.chunk_size_bytes = 8 * 1024;
  const auto written = MakeMessages(600);
  WriteMcap(dir / "a.mcap", o, written);
  McapReader r(dir / "a.mcap");
  EXPECT_EQ(r.linear_scan_reason(), "");
  EXPECT_FALSE(r.truncated());
  EXPECT_GT(r.chunks().size(), 20u);
  for (const auto& c : r.chunks()) EXPECT_EQ(c.compression, GetParam());
  ExpectSame(r, written);
}

TEST_P(McapCompressionTest, WithoutASummaryIsReadByLinearScan) {
  ScratchDir dir;
  McapWriterOptions o;
  o.compression = GetParam();
  o.chunk_size_bytes = 8 * 1024;
  o.write_summary = false;
  const auto written = MakeMessages(300);
  WriteMcap(dir / "a.mcap", o, written);
  McapReader r(dir / "a.mcap");
  EXPECT_THAT(r.linear_scan_reason(), HasSubstr("no summary section"));
  EXPECT_FALSE(r.truncated());
  ExpectSame(r, written);
}

INSTANTIATE_TEST_SUITE_P(Compressions, McapCompressionTest, ::testing::Values("", "zstd", "lz4"),
                         [](const auto& p) { return p.param.empty() ? std::string("none") : p.param; });

TEST(McapReader, OneMessagePerChunkAndMessagesLargerThanAChunk) {
  ScratchDir dir;
  for (const std::string compression : {"", "zstd", "lz4"}) {
    McapWriterOptions o;
    o.compression = compression;
    o.chunk_size_bytes = 1;  // every message closes its chunk
    const auto tiny = MakeMessages(50);
    WriteMcap(dir / "tiny.mcap", o, tiny);
    McapReader r(dir / "tiny.mcap");
    EXPECT_EQ(r.chunks().size(), 50u);
    ExpectSame(r, tiny);

    o.chunk_size_bytes = 16 * 1024;
    const auto large = MakeMessages(40, 7, 1024 * 1024 + 3);  // 1 MiB messages among small ones
    WriteMcap(dir / "large.mcap", o, large);
    McapReader indexed(dir / "large.mcap");
    ExpectSame(indexed, large);
    o.write_summary = false;
    WriteMcap(dir / "large_linear.mcap", o, large);
    McapReader linear(dir / "large_linear.mcap");
    EXPECT_NE(linear.linear_scan_reason(), "");
    ExpectSame(linear, large);
  }
}

TEST(McapReader, SortsByLogTimeAcrossChunks) {
  ScratchDir dir;
  McapWriterOptions o;
  o.chunk_size_bytes = 2000;
  auto written = MakeMessages(200);
  // Log times jump back by 5 ms every 10 messages (a late publisher).
  for (size_t i = 0; i < written.size(); ++i) written[i].log_time_ns -= (i % 10 == 9) ? 5'000'000 : 0;
  WriteMcap(dir / "a.mcap", o, written);
  McapReader r(dir / "a.mcap");
  std::vector<Written> sorted = written;
  std::stable_sort(sorted.begin(), sorted.end(),
                   [](const Written& a, const Written& b) { return a.log_time_ns < b.log_time_ns; });
  std::vector<uint64_t> times;
  for (const auto& m : r.messages()) times.push_back(m.log_time_ns);
  EXPECT_TRUE(std::is_sorted(times.begin(), times.end()));
  for (size_t i = 0; i < sorted.size(); ++i) {
    const McapReader::Message m = r.Read(r.messages()[i]);
    EXPECT_EQ(std::vector<uint8_t>(m.data, m.data + m.size), sorted[i].data) << i;
  }
}

TEST(McapReader, CutShortFallsBackToALinearScanOfTheWholeChunks) {
  ScratchDir dir;
  McapWriterOptions o;
  o.compression = "zstd";
  o.chunk_size_bytes = 4 * 1024;
  const auto written = MakeMessages(300);
  WriteMcap(dir / "a.mcap", o, written);
  const uint64_t size = std::filesystem::file_size(dir / "a.mcap");
  {
    // Only the trailing magic lost: no footer, but the data section is complete.
    testing::CopyTruncated(dir / "a.mcap", dir / "no_footer.mcap", size - 4);
    McapReader r(dir / "no_footer.mcap");
    EXPECT_THAT(r.linear_scan_reason(), HasSubstr("no footer"));
    EXPECT_FALSE(r.truncated());
    ExpectSame(r, written);
  }
  {
    // Cut in the middle: the messages of the whole chunks before the cut remain.
    testing::CopyTruncated(dir / "a.mcap", dir / "half.mcap", size / 2);
    McapReader r(dir / "half.mcap");
    EXPECT_THAT(r.linear_scan_reason(), HasSubstr("no footer"));
    EXPECT_TRUE(r.truncated());
    EXPECT_LE(r.readable_bytes(), size / 2);
    ASSERT_GT(r.messages().size(), 50u);
    ASSERT_LT(r.messages().size(), 300u);
    std::vector<Written> head(written.begin(), written.begin() + long(r.messages().size()));
    std::vector<uint8_t> got;
    for (size_t i = 0; i < head.size(); ++i) {
      const McapReader::Message m = r.Read(r.messages()[i]);
      EXPECT_EQ(std::vector<uint8_t>(m.data, m.data + m.size), head[i].data) << i;
    }
  }
  {
    // Nothing but the magic and part of the header.
    testing::CopyTruncated(dir / "a.mcap", dir / "stub.mcap", 12);
    McapReader r(dir / "stub.mcap");
    EXPECT_TRUE(r.truncated());
    EXPECT_TRUE(r.messages().empty());
  }
}

// rosbag_reader_fuzz: a file without a summary (read linearly) whose one
// message names a channel no channel record declares; the ROS 2 reader took a
// topic for it from an empty list.
TEST(McapReader, MessageOnAnUndeclaredChannelIsAnError) {
  const std::string path = std::string(FORESTINV_SOURCE_DIR) +
                           "/tests/fuzz/regressions/rosbag_reader/mcap-message-on-undeclared-channel.mcap";
  EXPECT_THAT(ErrorOf([&] { McapReader r(path); }),
              AllOf(StartsWith(path + ": message on channel "), HasSubstr(", which no channel record declares")));
}

TEST(McapReader, BadMagicNamesTheFile) {
  ScratchDir dir;
  testing::WriteFile(dir / "x.mcap", "#ROSBAG V2.0\nnot mcap at all");
  EXPECT_THAT(ErrorOf([&] { McapReader r(dir / "x.mcap"); }),
              AllOf(StartsWith(dir / "x.mcap" + ": not an MCAP file"), HasSubstr("#ROSBAG ")));
  testing::WriteFile(dir / "empty.mcap", "");
  EXPECT_THAT(ErrorOf([&] { McapReader r(dir / "empty.mcap"); }), HasSubstr("empty file"));
}

TEST(McapReader, UnknownCompressionNamesTheFileAndCompression) {
  ScratchDir dir;
  McapWriterOptions o;
  o.compression = "lz4";
  o.chunk_size_bytes = 4 * 1024;
  WriteMcap(dir / "a.mcap", o, MakeMessages(100));
  Patch(dir / "a.mcap", std::string("\x03\0\0\0lz4", 7), std::string("\x03\0\0\0xz9", 7));
  // Indexed (the summary CRC now fails, so it is scanned) or not: the first chunk stops it.
  const std::string e = ReadAllError(dir / "a.mcap");
  EXPECT_THAT(e, AllOf(StartsWith(dir / "a.mcap" + ": chunk at byte "), HasSubstr("unknown compression \"xz9\"")));
  EXPECT_EQ(e.find('\n'), std::string::npos);
}

TEST(McapReader, CorruptChunkFailsItsCrc) {
  ScratchDir dir;
  McapWriterOptions o;
  o.compression = "";
  o.chunk_size_bytes = 4 * 1024;
  auto written = MakeMessages(100);
  written[10].data.assign(64, 0xAB);
  WriteMcap(dir / "a.mcap", o, written);
  Patch(dir / "a.mcap", std::string(64, char(0xAB)), std::string(63, char(0xAB)) + char(0xAC));
  const std::string e = ReadAllError(dir / "a.mcap");
  EXPECT_THAT(e, AllOf(StartsWith(dir / "a.mcap" + ": chunk at byte "), HasSubstr("CRC mismatch")));
  // Without the summary the scan meets it while opening.
  o.write_summary = false;
  WriteMcap(dir / "b.mcap", o, written);
  Patch(dir / "b.mcap", std::string(64, char(0xAB)), std::string(63, char(0xAB)) + char(0xAC));
  EXPECT_THAT(ErrorOf([&] { McapReader r(dir / "b.mcap"); }),
              AllOf(StartsWith(dir / "b.mcap" + ": chunk at byte "), HasSubstr("CRC mismatch")));
  // Without CRCs the same bytes are read as they are.
  o.write_crcs = false;
  WriteMcap(dir / "c.mcap", o, written);
  EXPECT_EQ(ReadAllError(dir / "c.mcap"), "");
}

TEST(McapReader, CorruptSummaryIsNotTrustedButTheDataIsRead) {
  ScratchDir dir;
  McapWriterOptions o;
  o.chunk_size_bytes = 4 * 1024;
  const auto written = MakeMessages(100);
  WriteMcap(dir / "a.mcap", o, written);
  Patch(dir / "a.mcap", "/topic2", "/topicX", true);  // the summary's copy of the channel
  McapReader r(dir / "a.mcap");
  EXPECT_THAT(r.linear_scan_reason(), HasSubstr("summary CRC mismatch"));
  EXPECT_EQ(r.messages().size(), written.size());
}

}  // namespace
}  // namespace forestinv::io
