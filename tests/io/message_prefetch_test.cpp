// MessagePrefetch: the reader's messages in its order, never more than
// kScansAhead scans read ahead, the reader's error rethrown after the
// messages before it, and an early stop that does not wait for the end.
#include "forestinv/io/message_prefetch.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <thread>

#include "forestinv/core/error.hpp"

namespace forestinv::io {
namespace {

// Message i is a scan when i % 3 == 0, else an IMU sample; stamp = i. Throws
// an Error at message `fail_at` (none when negative).
class CountingReader : public SurveyReader {
 public:
  CountingReader(int64_t count, int64_t fail_at) : count_(count), fail_at_(fail_at) {}
  const LogSummary& Summary() const override { return summary_; }
  const ReadStats& Stats() const override { return stats_; }
  bool Next(LogMessage* message) override {
    const int64_t i = next_.load();
    if (i == fail_at_) throw Error("counting.bag: broken chunk at message " + std::to_string(i));
    if (i >= count_) return false;
    *message = LogMessage();
    message->kind = i % 3 == 0 ? LogMessage::Kind::kScan : LogMessage::Kind::kImu;
    message->stamp_ns = i;
    if (message->kind == LogMessage::Kind::kScan) message->scan.stamp_ns = i;
    next_.store(i + 1);
    return true;
  }
  int64_t read() const { return next_.load(); }

 private:
  int64_t count_, fail_at_;
  std::atomic<int64_t> next_{0};
  LogSummary summary_;
  ReadStats stats_;
};

TEST(MessagePrefetch, HandsOutTheReadersMessagesInOrder) {
  CountingReader reader(5000, -1);
  MessagePrefetch prefetch(reader);
  LogMessage m;
  int64_t expected = 0;
  while (prefetch.Next(&m)) {
    ASSERT_EQ(m.stamp_ns, expected);
    ASSERT_EQ(m.kind == LogMessage::Kind::kScan, expected % 3 == 0);
    ++expected;
  }
  EXPECT_EQ(expected, 5000);
  EXPECT_FALSE(prefetch.Next(&m));  // and stays at the end
}

TEST(MessagePrefetch, ReadsAtMostAFewScansAhead) {
  CountingReader reader(100000, -1);
  MessagePrefetch prefetch(reader);
  LogMessage m;
  ASSERT_TRUE(prefetch.Next(&m));  // the first scan
  // Give the thread time to fill its queue: it stops kScansAhead scans on
  // (every third message is a scan, and it holds the one it read last).
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  EXPECT_LE(reader.read(), 3 * static_cast<int64_t>(MessagePrefetch::kScansAhead) + 3);
  EXPECT_GE(reader.read(), 3);
}

TEST(MessagePrefetch, RethrowsTheReadersErrorAfterTheMessagesBeforeIt) {
  CountingReader reader(1000, 500);
  MessagePrefetch prefetch(reader);
  LogMessage m;
  int64_t got = 0;
  try {
    while (prefetch.Next(&m)) {
      ASSERT_EQ(m.stamp_ns, got);
      ++got;
    }
    FAIL() << "expected the reader's error";
  } catch (const Error& e) {
    EXPECT_EQ(got, 500);
    EXPECT_NE(std::string(e.what()).find("counting.bag: broken chunk at message 500"), std::string::npos) << e.what();
  }
}

TEST(MessagePrefetch, StopsEarlyWithoutReadingToTheEnd) {
  CountingReader reader(10000000, -1);
  {
    MessagePrefetch prefetch(reader);
    LogMessage m;
    ASSERT_TRUE(prefetch.Next(&m));
  }  // joined here
  EXPECT_LT(reader.read(), 10000);
}

}  // namespace
}  // namespace forestinv::io
