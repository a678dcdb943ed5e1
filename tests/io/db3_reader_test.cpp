// rosbag2 sqlite3 storage: what the writer stores reads back in timestamp
// order with its topics; files that are not rosbag2 databases are named.
#include "forestinv/io/db3_reader.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sqlite3.h>

#include "forestinv/core/error.hpp"
#include "forestinv/io/db3_writer.hpp"
#include "support/test_support.hpp"

namespace forestinv::io {
namespace {

using ::testing::StartsWith;

TEST(Db3, WrittenMessagesReadBackInTimestampOrder) {
  testing::ScratchDir dir;
  {
    Db3Writer w(dir / "a.db3");
    const int64_t points = w.AddTopic("/points", "sensor_msgs/msg/PointCloud2", "cdr");
    const int64_t imu = w.AddTopic("/imu", "sensor_msgs/msg/Imu", "cdr");
    for (int i = 0; i < 20; ++i) {
      const std::vector<uint8_t> data(size_t(i + 1), uint8_t(i));
      // Written out of order: every fifth message is late.
      w.Write(i % 2 ? imu : points, i % 5 == 4 ? 100 * i - 250 : 100 * i, data.data(), data.size());
    }
    w.Close();
  }
  Db3Reader r(dir / "a.db3");
  ASSERT_EQ(r.topics().size(), 2u);
  EXPECT_EQ(r.topics()[0].name, "/points");
  EXPECT_EQ(r.topics()[0].type, "sensor_msgs/msg/PointCloud2");
  EXPECT_EQ(r.topics()[0].serialization_format, "cdr");
  EXPECT_EQ(r.topics()[0].message_count, 10u);
  EXPECT_EQ(r.topics()[1].message_count, 10u);
  EXPECT_EQ(r.topics()[1].last_ns, 1700);  // 1900 - 250: the late one
  r.Start({r.topics()[0].id, r.topics()[1].id});
  int64_t id = 0, ts = 0, previous = -1000;
  const uint8_t* data = nullptr;
  size_t size = 0, n = 0;
  while (r.Next(&id, &ts, &data, &size)) {
    EXPECT_GE(ts, previous);
    previous = ts;
    ASSERT_GE(size, 1u);
    EXPECT_EQ(data[0], uint8_t(size - 1));
    ++n;
  }
  EXPECT_EQ(n, 20u);
  r.Start({r.topics()[1].id});
  n = 0;
  while (r.Next(&id, &ts, &data, &size)) n += id == r.topics()[1].id;
  EXPECT_EQ(n, 10u);
}

TEST(Db3, NotARosbagDatabaseIsNamed) {
  testing::ScratchDir dir;
  testing::WriteFile(dir / "text.db3", "hello, this is not sqlite at all, just some words");
  EXPECT_THAT([&] { Db3Reader r(dir / "text.db3"); },
              ::testing::ThrowsMessage<Error>(StartsWith(dir / "text.db3" + ": not a rosbag2 sqlite3 file")));
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open((dir / "other.db3").c_str(), &db), SQLITE_OK);
  sqlite3_exec(db, "CREATE TABLE cats(name TEXT);", nullptr, nullptr, nullptr);
  sqlite3_close(db);
  EXPECT_THAT([&] { Db3Reader r(dir / "other.db3"); },
              ::testing::ThrowsMessage<Error>(StartsWith(dir / "other.db3" + ": not a rosbag2 sqlite3 file")));
  EXPECT_THAT([&] { Db3Reader r(dir / "missing.db3"); },
              ::testing::ThrowsMessage<Error>(StartsWith(dir / "missing.db3" + ": no such file")));
}

}  // namespace
}  // namespace forestinv::io
