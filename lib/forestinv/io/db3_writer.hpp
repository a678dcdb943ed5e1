#pragma once
// Writes rosbag2 sqlite3 storage (.db3) with the tables rosbag2 creates (schema
// version 3), in one transaction committed by Close(). For the simulator and tests.
#include <cstdint>
#include <string>

struct sqlite3;
struct sqlite3_stmt;

namespace forestinv::io {

class Db3Writer {
 public:
  // Creates (or replaces) `path`; throws Error naming it.
  explicit Db3Writer(const std::string& path);
  ~Db3Writer();  // closes without throwing
  Db3Writer(const Db3Writer&) = delete;
  Db3Writer& operator=(const Db3Writer&) = delete;

  // Returns the topic id.
  int64_t AddTopic(const std::string& name, const std::string& type, const std::string& serialization_format,
                   const std::string& offered_qos_profiles = "");
  void Write(int64_t topic_id, int64_t timestamp_ns, const uint8_t* data, size_t size);
  // Commits; the file is complete only after this. Further calls do nothing.
  void Close();

 private:
  [[noreturn]] void Fail(const std::string& what) const;
  void Exec(const char* sql);
  std::string path_;
  sqlite3* db_ = nullptr;
  sqlite3_stmt* insert_ = nullptr;
  int64_t next_topic_id_ = 1;
};

}  // namespace forestinv::io
