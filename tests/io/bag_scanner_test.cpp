#include "forestinv/io/bag_scanner.hpp"
#include "forestinv/io/rosbag_reader.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <rosbag/bag.h>
#include <rosbag/view.h>
#include <sensor_msgs/Imu.h>

#include <cstring>
#include <map>
#include <set>
#include <tuple>

#include "forestinv/core/error.hpp"
#include "support/bag_writer.hpp"
#include "support/test_support.hpp"

namespace forestinv::io {
namespace {

using testing::BagCompression;
using ::testing::HasSubstr;
using testing::ScratchDir;

// (receive time, topic, size, FNV-1a of the bytes): a message's identity.
using MessageKey = std::tuple<int64_t, std::string, uint32_t, uint64_t>;

uint64_t Fnv(const uint8_t* p, uint32_t n) {
  uint64_t h = 1469598103934665603ull;
  for (uint32_t i = 0; i < n; ++i) h = (h ^ p[i]) * 1099511628211ull;
  return h;
}

std::multiset<MessageKey> RosbagMessages(const std::string& path) {
  rosbag::Bag bag(path);
  rosbag::View view(bag);
  std::multiset<MessageKey> keys;
  std::vector<uint8_t> buffer;
  for (const rosbag::MessageInstance& m : view) {
    buffer.resize(m.size());
    ros::serialization::OStream out(buffer.data(), uint32_t(buffer.size()));
    m.write(out);
    keys.emplace(int64_t(m.getTime().toNSec()), m.getTopic(), m.size(), Fnv(buffer.data(), m.size()));
  }
  return keys;
}

std::multiset<MessageKey> ScannedMessages(BagScanner& scanner) {
  std::multiset<MessageKey> keys;
  for (const auto& e : scanner.entries()) {
    const auto bytes = scanner.Read(e);
    keys.emplace(e.time_ns, scanner.FindConnection(e.connection_id)->topic, bytes.second,
                 Fnv(bytes.first, bytes.second));
  }
  return keys;
}

std::string Survey(const ScratchDir& dir, BagCompression compression) {
  testing::SurveySpec spec;
  spec.compression = compression;
  spec.duration_s = 3.0;
  spec.points_per_scan = 800;
  const std::string path = dir / "survey.bag";
  WriteSurveyBag(path, spec);
  return path;
}

const char* CompressionName(BagCompression c) {
  return c == BagCompression::kBz2 ? "bz2" : c == BagCompression::kLz4 ? "lz4" : "none";
}

class BagScannerCompression : public ::testing::TestWithParam<BagCompression> {};

TEST_P(BagScannerCompression, CompleteBagMatchesRosbag) {
  ScratchDir dir;
  const std::string path = Survey(dir, GetParam());
  BagScanner scanner(path);
  EXPECT_EQ(scanner.stop_reason(), "");
  EXPECT_EQ(scanner.readable_bytes(), scanner.file_bytes());
  ASSERT_EQ(scanner.connections().size(), 3u);
  std::map<std::string, std::string> types;
  for (const auto& c : scanner.connections()) types[c.topic] = c.type;
  EXPECT_EQ(types["/points"], "sensor_msgs/PointCloud2");
  EXPECT_EQ(types["/imu"], "sensor_msgs/Imu");
  EXPECT_EQ(types["/fix"], "sensor_msgs/NavSatFix");
  EXPECT_EQ(scanner.connections().front().md5sum.size(), 32u);
  EXPECT_EQ(scanner.entries().size(), 30u + 600u + 3u);
  for (size_t i = 1; i < scanner.entries().size(); ++i) {
    ASSERT_LE(scanner.entries()[i - 1].time_ns, scanner.entries()[i].time_ns);
  }
  EXPECT_EQ(ScannedMessages(scanner), RosbagMessages(path));

  const char* name = CompressionName(GetParam());
  EXPECT_GE(scanner.chunk_compressions().size(), 3u);  // 64 KB chunks
  EXPECT_EQ(CompressionSummary(scanner.chunk_compressions()), name);
  const BagFileHead head = ReadBagFileHead(path);
  EXPECT_TRUE(head.is_bag);
  EXPECT_TRUE(head.IndexInFile());
  EXPECT_EQ(head.conn_count, 3u);
  EXPECT_EQ(head.chunk_count, scanner.chunk_compressions().size());
  EXPECT_EQ(ReadChunkCompressions(path, head), scanner.chunk_compressions());
  // rosbag's own index is sound, down to the message records it points at.
  EXPECT_EQ(IndexProblem(path, head), "");
  EXPECT_EQ(IndexedRecordProblem(path, head), "");
  const std::vector<BagChunkHead> chunks = ReadChunkHeads(path, head);
  ASSERT_EQ(chunks.size(), head.chunk_count);
  for (const BagChunkHead& c : chunks) EXPECT_GT(c.uncompressed_size, 0u);
}

TEST_P(BagScannerCompression, TruncatedBagYieldsWholeChunksBeforeTheCut) {
  ScratchDir dir;
  const std::string path = Survey(dir, GetParam());
  BagScanner full(path);
  const std::multiset<MessageKey> all = ScannedMessages(full);
  const uint64_t cut = full.file_bytes() * 6 / 10;
  const std::string cut_path = dir / "cut.bag";
  testing::CopyTruncated(path, cut_path, cut);

  BagScanner scanner(cut_path);
  EXPECT_THAT(scanner.stop_reason(), HasSubstr("cut off"));
  EXPECT_EQ(scanner.file_bytes(), cut);
  EXPECT_LE(scanner.readable_bytes(), cut);
  EXPECT_GT(scanner.readable_bytes(), cut / 2);
  EXPECT_FALSE(ReadBagFileHead(cut_path).IndexInFile());
  const std::multiset<MessageKey> read = ScannedMessages(scanner);
  EXPECT_GT(read.size(), all.size() / 3);
  EXPECT_LT(read.size(), all.size());
  for (const auto& key : read) EXPECT_EQ(all.count(key), 1u);
  // What was read is the start of the survey: nothing is missing before the last message read.
  const int64_t last = scanner.entries().back().time_ns;
  size_t before = 0;
  for (const auto& key : all) before += std::get<0>(key) <= last ? 1 : 0;
  EXPECT_LE(before - read.size(), 40u);  // at most the tail of the chunk being written
}

INSTANTIATE_TEST_SUITE_P(All, BagScannerCompression,
                         ::testing::Values(BagCompression::kNone, BagCompression::kBz2, BagCompression::kLz4),
                         [](const auto& test_info) { return std::string(CompressionName(test_info.param)); });

// A recorder killed mid-chunk leaves index_pos = 0 and the open chunk's header
// sizes 0, so that chunk's records follow it as if at top level.
TEST(BagScanner, UnfinishedRecording) {
  ScratchDir dir;
  const std::string path = Survey(dir, BagCompression::kNone);
  const size_t total = BagScanner(path).entries().size();
  std::string bytes = testing::ReadFile(path);
  const size_t k = bytes.rfind("compression=none");
  ASSERT_NE(k, std::string::npos);
  uint32_t header_len, data_len;
  std::memcpy(&header_len, &bytes[k - 8], 4);
  const size_t data_len_pos = k - 4 + header_len;
  std::memcpy(&data_len, &bytes[data_len_pos], 4);
  const size_t chunk_end = data_len_pos + 4 + data_len;
  std::memset(&bytes[data_len_pos], 0, 4);
  const size_t size_field = bytes.find("size=", k);
  ASSERT_LT(size_field, data_len_pos);
  std::memset(&bytes[size_field + 5], 0, 4);
  const size_t index_pos = bytes.find("index_pos=");
  std::memset(&bytes[index_pos + 10], 0, 8);
  testing::WriteFile(dir / "recording.bag", bytes.substr(0, chunk_end));

  EXPECT_EQ(ReadBagFileHead(dir / "recording.bag").index_pos, 0u);
  BagScanner scanner(dir / "recording.bag");
  EXPECT_EQ(scanner.stop_reason(), "");
  EXPECT_EQ(scanner.entries().size(), total);
  EXPECT_EQ(scanner.connections().size(), 3u);
}

// rosbag parses the data of a connection record as a header too, trusting the
// length of every field in it (ros::Header::parse); one running past the
// record's end read past rosbag's buffer (rosbag_reader_fuzz).
TEST(BagScanner, IndexProblemFindsAConnectionHeaderFieldPastItsRecord) {
  ScratchDir dir;
  const std::string path = Survey(dir, BagCompression::kNone);
  const BagFileHead head = ReadBagFileHead(path);
  ASSERT_EQ(IndexProblem(path, head), "");
  std::string bytes = testing::ReadFile(path);
  uint32_t header_len = 0;  // of the index's first record, a connection
  std::memcpy(&header_len, &bytes[head.index_pos], 4);
  const size_t first_field = head.index_pos + 4 + header_len + 4;
  const uint32_t past = 1u << 16;
  std::memcpy(&bytes[first_field], &past, 4);
  testing::WriteFile(dir / "damaged.bag", bytes);
  EXPECT_EQ(IndexProblem(dir / "damaged.bag", head),
            "malformed connection header in the index at byte " + std::to_string(head.index_pos));
}

// rosbag reads a chunk info record's (connection, count) pairs and then the
// next record from where they end, not from where the record's data length
// says: 8 more bytes in the first of them made it read them as the next
// header's length, and allocate 4 GiB (found reading rosbag's code).
TEST(BagScanner, IndexProblemFindsAChunkInfoLongerThanItsConnections) {
  ScratchDir dir;
  const std::string path = Survey(dir, BagCompression::kNone);
  const BagFileHead head = ReadBagFileHead(path);
  ASSERT_GE(head.chunk_count, 2u);
  const std::string bytes = testing::ReadFile(path);
  const size_t field = bytes.find(std::string("chunk_pos="), head.index_pos);  // a chunk info's first field
  ASSERT_NE(field, std::string::npos);
  const size_t record = field - 8;
  uint32_t header_len = 0, data_len = 0;
  std::memcpy(&header_len, &bytes[record], 4);
  std::memcpy(&data_len, &bytes[record + 4 + header_len], 4);
  const size_t data_end = record + 8 + header_len + data_len;
  std::string longer = bytes.substr(0, data_end) + std::string("\xf0\xff\xff\xff\0\0\0\0", 8) + bytes.substr(data_end);
  const uint32_t longer_len = data_len + 8;
  std::memcpy(&longer[record + 4 + header_len], &longer_len, 4);
  testing::WriteFile(dir / "longer.bag", longer);
  EXPECT_EQ(IndexProblem(dir / "longer.bag", ReadBagFileHead(dir / "longer.bag")),
            "chunk info in the index at byte " + std::to_string(record) + " holds " + std::to_string(longer_len) +
                " bytes for " + std::to_string(data_len / 8) + " connections");
}

// Where the first chunk of a compression keeps its declared size, and where it ends.
struct ChunkSpan {
  size_t size_field = 0;  // the value of its size= field
  size_t end = 0;
};
ChunkSpan FindChunk(const std::string& bytes, const std::string& compression) {
  const size_t k = bytes.find("compression=" + compression);
  EXPECT_NE(k, std::string::npos);
  uint32_t header_len = 0, data_len = 0;
  std::memcpy(&header_len, &bytes[k - 8], 4);  // the field's length, then the header's before it
  const size_t data_len_pos = k - 4 + header_len;
  std::memcpy(&data_len, &bytes[data_len_pos], 4);
  ChunkSpan span;
  span.size_field = bytes.find("size=", k - 4) + 5;
  span.end = data_len_pos + 4 + data_len;
  return span;
}

// rosbag reads a compressed chunk's records from a buffer of the size its
// header declares, trusting every length in them; IndexedRecordProblem
// decompresses the chunk to check them.
TEST(BagScanner, IndexedRecordProblemChecksRecordsInCompressedChunks) {
  for (const BagCompression compression : {BagCompression::kLz4, BagCompression::kBz2}) {
    SCOPED_TRACE(CompressionName(compression));
    ScratchDir dir;
    const std::string path = Survey(dir, compression);
    const BagFileHead head = ReadBagFileHead(path);
    const std::string bytes = testing::ReadFile(path);
    const ChunkSpan chunk = FindChunk(bytes, CompressionName(compression));

    // The first index entry after the chunk points one byte into its record:
    // rosbag would take a length of the header for the header's own (2^24 or more).
    std::string shifted = bytes;
    uint32_t index_header_len = 0, offset = 0;
    std::memcpy(&index_header_len, &shifted[chunk.end], 4);
    const size_t first_offset = chunk.end + 4 + index_header_len + 4 + 8;
    std::memcpy(&offset, &shifted[first_offset], 4);
    ++offset;
    std::memcpy(&shifted[first_offset], &offset, 4);
    testing::WriteFile(dir / "shifted.bag", shifted);
    EXPECT_EQ(IndexProblem(dir / "shifted.bag", head), "");
    EXPECT_THAT(IndexedRecordProblem(dir / "shifted.bag", head),
                HasSubstr(": the message record its index puts at offset " + std::to_string(offset) +
                          " has a header running past its end"));

    // The chunk declares 1000 bytes more than it decompresses to: rosbag's bz2
    // path leaves them unwritten, its lz4 path throws.
    std::string longer = bytes;
    uint32_t declared = 0;
    std::memcpy(&declared, &longer[chunk.size_field], 4);
    declared += 1000;
    std::memcpy(&longer[chunk.size_field], &declared, 4);
    testing::WriteFile(dir / "longer.bag", longer);
    EXPECT_EQ(IndexProblem(dir / "longer.bag", head), "");
    EXPECT_THAT(IndexedRecordProblem(dir / "longer.bag", head), HasSubstr(" unreadable ("));
  }
}

// IndexedRecordProblem decodes LZ4 chunks without their content checksum
// (rosbag verifies it when it reads them): a chunk whose checksum is wrong
// passes the check, and reading it then fails with an error naming the bag.
TEST(BagScanner, Lz4ChecksumIsLeftToRosbagAndStillCaught) {
  ScratchDir dir;
  const std::string path = Survey(dir, BagCompression::kLz4);
  const BagFileHead head = ReadBagFileHead(path);
  std::string bytes = testing::ReadFile(path);
  const ChunkSpan chunk = FindChunk(bytes, "lz4");
  bytes[chunk.end - 1] = static_cast<char>(bytes[chunk.end - 1] ^ 0x5a);  // the frame's last byte: its checksum
  const std::string damaged = dir / "checksum.bag";
  testing::WriteFile(damaged, bytes);
  EXPECT_EQ(IndexProblem(damaged, head), "");
  EXPECT_EQ(IndexedRecordProblem(damaged, head), "");
  // (Opening reads the first messages already, to describe the log.)
  const std::string error = testing::ErrorOf([&] {
    auto reader = OpenRosbag(damaged, {});
    LogMessage m;
    while (reader->Next(&m)) {
    }
  });
  EXPECT_THAT(error, HasSubstr(damaged + ": "));
}

TEST(BagScanner, RealBz2BagCutInHalf) {
  std::string real;
  FORESTINV_REQUIRE_SHARED("rosbag/robot_localization_test1.bag", real);
  ScratchDir dir;
  const uint64_t size = std::filesystem::file_size(real);
  testing::CopyTruncated(real, dir / "half.bag", size / 2);
  BagScanner scanner(dir / "half.bag");
  EXPECT_FALSE(scanner.stop_reason().empty());
  ASSERT_FALSE(scanner.chunk_compressions().empty());
  EXPECT_EQ(CompressionSummary(scanner.chunk_compressions()), "bz2");
  const BagConnection* imu = nullptr;
  for (const auto& c : scanner.connections()) {
    if (c.topic == "/imu/data") imu = &c;
  }
  ASSERT_NE(imu, nullptr);
  EXPECT_EQ(imu->type, "sensor_msgs/Imu");
  size_t imu_count = 0;
  double norm_sum = 0;
  for (const auto& e : scanner.entries()) {
    if (e.connection_id != imu->id) continue;
    const auto bytes = scanner.Read(e);
    sensor_msgs::Imu msg;
    ros::serialization::IStream in(const_cast<uint8_t*>(bytes.first), bytes.second);
    ros::serialization::deserialize(in, msg);
    norm_sum +=
        Eigen::Vector3d(msg.linear_acceleration.x, msg.linear_acceleration.y, msg.linear_acceleration.z)
            .norm();
    ++imu_count;
  }
  // About half of the 11,865 IMU messages, each a real sample with gravity in it.
  EXPECT_GT(imu_count, 11865u * 4 / 10);
  EXPECT_LT(imu_count, 11865u * 6 / 10);
  EXPECT_NEAR(norm_sum / double(imu_count), 9.8, 0.3);
}

TEST(BagScanner, NotABagOrMissing) {
  ScratchDir dir;
  testing::WriteFile(dir / "notes.bag", "hello world\n");
  const BagFileHead head = ReadBagFileHead(dir / "notes.bag");
  EXPECT_FALSE(head.is_bag);
  EXPECT_EQ(head.magic, "hello world");
  try {
    BagScanner scanner(dir / "notes.bag");
    FAIL() << "expected an Error";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr(dir / "notes.bag"));
    EXPECT_THAT(e.what(), HasSubstr("not a ROS1 bag"));
  }
  try {
    ReadBagFileHead(dir / "missing.bag");
    FAIL() << "expected an Error";
  } catch (const Error& e) {
    EXPECT_EQ(std::string(e.what()), dir / "missing.bag" + ": no such file");
  }
}

TEST(BagScanner, CompressionSummary) {
  EXPECT_EQ(CompressionSummary({}), "none");
  EXPECT_EQ(CompressionSummary({"bz2", "bz2"}), "bz2");
  EXPECT_EQ(CompressionSummary({"none", "bz2", "none"}), "mixed: bz2, none");
}

}  // namespace
}  // namespace forestinv::io
