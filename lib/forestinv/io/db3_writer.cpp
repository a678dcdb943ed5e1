#include "forestinv/io/db3_writer.hpp"

#include <sqlite3.h>

#include <filesystem>

#include "forestinv/core/error.hpp"

namespace forestinv::io {

Db3Writer::Db3Writer(const std::string& path) : path_(path) {
  std::error_code ec;
  std::filesystem::remove(path, ec);
  if (sqlite3_open_v2(path.c_str(), &db_, SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE | SQLITE_OPEN_NOMUTEX,
                      nullptr) != SQLITE_OK) {
    const std::string why = db_ ? sqlite3_errmsg(db_) : "out of memory";
    sqlite3_close(db_);
    db_ = nullptr;
    throw Error(path + ": cannot create (" + why + ")");
  }
  // No journal: the file is written once, in one transaction, and is only
  // complete (valid) after Close().
  Exec("PRAGMA journal_mode=OFF; PRAGMA synchronous=OFF;");
  Exec("CREATE TABLE schema(schema_version INTEGER PRIMARY KEY, ros_distro TEXT NOT NULL);"
       "INSERT INTO schema VALUES (3, 'humble');"
       "CREATE TABLE metadata(id INTEGER PRIMARY KEY, metadata_version INTEGER NOT NULL, metadata TEXT NOT NULL);"
       "CREATE TABLE topics(id INTEGER PRIMARY KEY, name TEXT NOT NULL, type TEXT NOT NULL,"
       " serialization_format TEXT NOT NULL, offered_qos_profiles TEXT NOT NULL);"
       "CREATE TABLE messages(id INTEGER PRIMARY KEY, topic_id INTEGER NOT NULL, timestamp INTEGER NOT NULL,"
       " data BLOB NOT NULL);"
       "CREATE INDEX timestamp_idx ON messages (timestamp ASC);"
       "BEGIN;");
  if (sqlite3_prepare_v2(db_, "INSERT INTO messages (topic_id, timestamp, data) VALUES (?, ?, ?)", -1, &insert_,
                         nullptr) != SQLITE_OK) {
    Fail("cannot prepare the insert");
  }
}

Db3Writer::~Db3Writer() {
  try {
    Close();
  } catch (...) {
    // Lost: Close() reports it to callers who want to know.
  }
}

void Db3Writer::Fail(const std::string& what) const {
  throw Error(path_ + ": " + what + " (" + (db_ ? sqlite3_errmsg(db_) : "closed") + ")");
}

void Db3Writer::Exec(const char* sql) {
  char* err = nullptr;
  if (sqlite3_exec(db_, sql, nullptr, nullptr, &err) != SQLITE_OK) {
    const std::string why = err ? err : "?";
    sqlite3_free(err);
    throw Error(path_ + ": " + why);
  }
}

int64_t Db3Writer::AddTopic(const std::string& name, const std::string& type, const std::string& serialization_format,
                            const std::string& offered_qos_profiles) {
  if (!db_) throw Error(path_ + ": write after Close()");
  sqlite3_stmt* q = nullptr;
  const char* sql = "INSERT INTO topics (id, name, type, serialization_format, offered_qos_profiles) VALUES (?,?,?,?,?)";
  if (sqlite3_prepare_v2(db_, sql, -1, &q, nullptr) != SQLITE_OK) Fail("cannot add topic " + name);
  const int64_t id = next_topic_id_++;
  sqlite3_bind_int64(q, 1, id);
  sqlite3_bind_text(q, 2, name.c_str(), -1, SQLITE_TRANSIENT);
  sqlite3_bind_text(q, 3, type.c_str(), -1, SQLITE_TRANSIENT);
  sqlite3_bind_text(q, 4, serialization_format.c_str(), -1, SQLITE_TRANSIENT);
  sqlite3_bind_text(q, 5, offered_qos_profiles.c_str(), -1, SQLITE_TRANSIENT);
  const int rc = sqlite3_step(q);
  sqlite3_finalize(q);
  if (rc != SQLITE_DONE) Fail("cannot add topic " + name);
  return id;
}

void Db3Writer::Write(int64_t topic_id, int64_t timestamp_ns, const uint8_t* data, size_t size) {
  if (!db_) throw Error(path_ + ": write after Close()");
  sqlite3_reset(insert_);
  sqlite3_bind_int64(insert_, 1, topic_id);
  sqlite3_bind_int64(insert_, 2, timestamp_ns);
  sqlite3_bind_blob64(insert_, 3, data, sqlite3_uint64(size), SQLITE_STATIC);
  if (sqlite3_step(insert_) != SQLITE_DONE) Fail("cannot write a message");
}

void Db3Writer::Close() {
  if (!db_) return;
  sqlite3_finalize(insert_);
  insert_ = nullptr;
  Exec("COMMIT;");
  const int rc = sqlite3_close(db_);
  db_ = nullptr;
  if (rc != SQLITE_OK) throw Error(path_ + ": cannot close");
}

}  // namespace forestinv::io
