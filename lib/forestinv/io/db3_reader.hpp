#pragma once
// rosbag2's sqlite3 storage (.db3): a `topics` table (id, name, type,
// serialization_format, offered_qos_profiles) and a `messages` table (id,
// topic_id, timestamp, data) with an index on timestamp. Read through
// Debian's libsqlite3, read-only; messages stream in timestamp order (insert
// order on ties). Hands out bytes only.
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

struct sqlite3;
struct sqlite3_stmt;

namespace forestinv::io {

struct Db3Topic {
  int64_t id = 0;
  std::string name, type, serialization_format;
  uint64_t message_count = 0;
  int64_t first_ns = 0, last_ns = 0;
};

class Db3Reader {
 public:
  // Throws Error "<path>: not a rosbag2 sqlite3 file (...)" when it is not one.
  explicit Db3Reader(const std::string& path);
  ~Db3Reader();
  Db3Reader(const Db3Reader&) = delete;
  Db3Reader& operator=(const Db3Reader&) = delete;

  const std::string& path() const { return path_; }
  const std::vector<Db3Topic>& topics() const { return topics_; }
  // (Re)starts the stream over the topics with these ids.
  void Start(const std::vector<int64_t>& topic_ids);
  // The bytes stay valid until the next Next() or Start().
  bool Next(int64_t* topic_id, int64_t* timestamp_ns, const uint8_t** data, size_t* size);

 private:
  [[noreturn]] void Fail(const std::string& what) const;
  std::string path_;
  sqlite3* db_ = nullptr;
  sqlite3_stmt* stmt_ = nullptr;
  std::vector<Db3Topic> topics_;
};

}  // namespace forestinv::io
