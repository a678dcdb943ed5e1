#include "forestinv/io/rosbag_backend.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <tuple>

#include "forestinv/io/bag_scanner.hpp"
#include "support/bag_writer.hpp"
#include "support/test_support.hpp"

namespace forestinv::io {
namespace {

using testing::BagCompression;
using testing::ScratchDir;
using testing::SurveySpec;

// (receive time, topic, bytes) of every message `backend` streams over `topics`.
using Message = std::tuple<int64_t, std::string, std::vector<uint8_t>>;
std::vector<Message> Stream(BagBackend& backend, const std::vector<std::string>& topics) {
  backend.Start(topics);
  std::vector<Message> all;
  RawBagMessage m;
  while (backend.Next(&m)) {
    if (!all.empty()) {
      EXPECT_LE(std::get<0>(all.back()), m.receive_ns) << "not in receive-time order";
    }
    all.emplace_back(m.receive_ns, *m.topic, std::vector<uint8_t>(m.data, m.data + m.size));
  }
  return all;
}

std::vector<TopicSummary> SortedTopics(BagBackend& backend) {
  std::vector<TopicSummary> topics = backend.Topics();
  std::sort(topics.begin(), topics.end(),
            [](const TopicSummary& a, const TopicSummary& b) { return a.name < b.name; });
  return topics;
}

// The index and the linear scan are two routes to the same messages.
TEST(RosbagBackend, IndexedAndScannedStreamTheSameMessages) {
  ScratchDir dir;
  SurveySpec spec;
  spec.compression = BagCompression::kBz2;
  const std::string path = dir / "survey.bag";
  const auto counts = testing::WriteSurveyBag(path, spec);
  const BagFileHead head = ReadBagFileHead(path);
  ASSERT_TRUE(head.IndexInFile());
  const std::unique_ptr<BagBackend> indexed = OpenIndexedBagBackend(path, head);
  ScannedBagBackend scanned(path);
  EXPECT_EQ(CompressionSummary(indexed->Compressions()), "bz2");
  EXPECT_EQ(CompressionSummary(scanned.Compressions()), "bz2");

  const std::vector<TopicSummary> a = SortedTopics(*indexed), b = SortedTopics(scanned);
  ASSERT_EQ(a.size(), 3u);
  ASSERT_EQ(b.size(), 3u);
  for (size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].name, b[i].name);
    EXPECT_EQ(a[i].type, b[i].type) << a[i].name;
    EXPECT_EQ(a[i].message_count, b[i].message_count) << a[i].name;
    EXPECT_EQ(a[i].first_stamp_ns, b[i].first_stamp_ns) << a[i].name;
    EXPECT_EQ(a[i].last_stamp_ns, b[i].last_stamp_ns) << a[i].name;
  }
  EXPECT_EQ(a[0].name, "/fix");
  EXPECT_EQ(a[0].message_count, counts.gnss);
  EXPECT_EQ(a[1].name, "/imu");
  EXPECT_EQ(a[1].message_count, counts.imu);
  EXPECT_EQ(a[2].name, "/points");
  EXPECT_EQ(a[2].message_count, counts.scans);

  // Messages received at the same time may come in either order: compare as sets.
  std::vector<Message> x = Stream(*indexed, {"/points", "/imu"}), y = Stream(scanned, {"/points", "/imu"});
  EXPECT_EQ(x.size(), counts.scans + counts.imu);
  std::sort(x.begin(), x.end());
  std::sort(y.begin(), y.end());
  EXPECT_TRUE(x == y);
  // Start() restarts the stream over other topics.
  EXPECT_EQ(Stream(*indexed, {"/fix"}).size(), counts.gnss);
  EXPECT_EQ(Stream(scanned, {"/fix"}).size(), counts.gnss);
  EXPECT_EQ(Stream(scanned, {"/nope"}).size(), 0u);
}

TEST(RosbagBackend, ScannedReadsACutBagUpToTheCut) {
  ScratchDir dir;
  const auto counts = testing::WriteSurveyBag(dir / "full.bag", SurveySpec{});
  const uint64_t size = std::filesystem::file_size(dir / "full.bag");
  testing::CopyTruncated(dir / "full.bag", dir / "cut.bag", size / 2);
  EXPECT_FALSE(ReadBagFileHead(dir / "cut.bag").IndexInFile());
  ScannedBagBackend scanned(dir / "cut.bag");
  EXPECT_LE(scanned.scanner().readable_bytes(), size / 2);
  EXPECT_EQ(scanned.scanner().file_bytes(), size / 2);
  const size_t streamed = Stream(scanned, {"/points", "/imu", "/fix"}).size();
  EXPECT_GT(streamed, 0u);
  EXPECT_LT(streamed, counts.scans + counts.imu + counts.gnss);
  EXPECT_EQ(streamed, scanned.scanner().entries().size());
}

}  // namespace
}  // namespace forestinv::io
