#include "forestinv/io/db3_reader.hpp"

#include <sqlite3.h>

#include <filesystem>

#include "forestinv/core/error.hpp"

namespace forestinv::io {

Db3Reader::Db3Reader(const std::string& path) : path_(path) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) throw Error(path + ": no such file");
  if (sqlite3_open_v2(path.c_str(), &db_, SQLITE_OPEN_READONLY | SQLITE_OPEN_NOMUTEX, nullptr) != SQLITE_OK) {
    const std::string why = db_ ? sqlite3_errmsg(db_) : "out of memory";
    sqlite3_close(db_);
    db_ = nullptr;
    throw Error(path + ": cannot open as sqlite3 (" + why + ")");
  }
  sqlite3_stmt* q = nullptr;
  const char* sql = "SELECT id, name, type, serialization_format FROM topics ORDER BY id";
  if (sqlite3_prepare_v2(db_, sql, -1, &q, nullptr) != SQLITE_OK) {
    const std::string why = sqlite3_errmsg(db_);
    sqlite3_close(db_);
    db_ = nullptr;
    throw Error(path + ": not a rosbag2 sqlite3 file (" + why + ")");
  }
  while (sqlite3_step(q) == SQLITE_ROW) {
    Db3Topic t;
    t.id = sqlite3_column_int64(q, 0);
    auto text = [&](int col) {
      const unsigned char* s = sqlite3_column_text(q, col);
      return s ? std::string(reinterpret_cast<const char*>(s)) : std::string();
    };
    t.name = text(1);
    t.type = text(2);
    t.serialization_format = text(3);
    topics_.push_back(std::move(t));
  }
  sqlite3_finalize(q);
  const char* counts = "SELECT topic_id, COUNT(*), MIN(timestamp), MAX(timestamp) FROM messages GROUP BY topic_id";
  if (sqlite3_prepare_v2(db_, counts, -1, &q, nullptr) != SQLITE_OK) {
    // The destructor does not run for a constructor that throws: close here
    // (db3_fuzz found the database leaked).
    const std::string why = sqlite3_errmsg(db_);
    sqlite3_close(db_);
    db_ = nullptr;
    throw Error(path + ": not a rosbag2 sqlite3 file (no messages table: " + why + ")");
  }
  while (sqlite3_step(q) == SQLITE_ROW) {
    const int64_t id = sqlite3_column_int64(q, 0);
    for (auto& t : topics_) {
      if (t.id != id) continue;
      t.message_count = uint64_t(sqlite3_column_int64(q, 1));
      t.first_ns = sqlite3_column_int64(q, 2);
      t.last_ns = sqlite3_column_int64(q, 3);
    }
  }
  sqlite3_finalize(q);
}

Db3Reader::~Db3Reader() {
  sqlite3_finalize(stmt_);
  sqlite3_close(db_);
}

void Db3Reader::Fail(const std::string& what) const {
  throw Error(path_ + ": " + what + " (" + sqlite3_errmsg(db_) + ")");
}

void Db3Reader::Start(const std::vector<int64_t>& topic_ids) {
  sqlite3_finalize(stmt_);
  stmt_ = nullptr;
  std::string in;
  for (int64_t id : topic_ids) in += (in.empty() ? "" : ",") + std::to_string(id);
  const std::string sql = "SELECT topic_id, timestamp, data FROM messages WHERE topic_id IN (" + in +
                          ") ORDER BY timestamp, id";
  if (sqlite3_prepare_v2(db_, sql.c_str(), -1, &stmt_, nullptr) != SQLITE_OK) Fail("cannot query messages");
}

bool Db3Reader::Next(int64_t* topic_id, int64_t* timestamp_ns, const uint8_t** data, size_t* size) {
  if (!stmt_) return false;
  const int rc = sqlite3_step(stmt_);
  if (rc == SQLITE_DONE) return false;
  if (rc != SQLITE_ROW) Fail("cannot read messages");
  *topic_id = sqlite3_column_int64(stmt_, 0);
  *timestamp_ns = sqlite3_column_int64(stmt_, 1);
  *data = static_cast<const uint8_t*>(sqlite3_column_blob(stmt_, 2));
  *size = size_t(sqlite3_column_bytes(stmt_, 2));
  return true;
}

}  // namespace forestinv::io
