#include "forestinv/io/ros2_bag.hpp"

#include <algorithm>
#include <cctype>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>

#include "forestinv/core/error.hpp"
#include "forestinv/io/db3_reader.hpp"
#include "forestinv/io/mcap_format.hpp"
#include "forestinv/io/mcap_reader.hpp"
#include "forestinv/io/ros2_metadata.hpp"

namespace fs = std::filesystem;

namespace forestinv::io {
namespace {

constexpr char kSqliteMagic[] = "SQLite format 3";  // and a NUL: 16 bytes

enum class Storage { kUnknown, kMcap, kSqlite };

Storage StorageOfFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  char head[16] = {};
  in.read(head, sizeof(head));
  if (in.gcount() >= 8 && std::memcmp(head, mcap::kMagic, mcap::kMagicSize) == 0) return Storage::kMcap;
  if (in.gcount() == 16 && std::memcmp(head, kSqliteMagic, sizeof(kSqliteMagic)) == 0) return Storage::kSqlite;
  return Storage::kUnknown;
}

// Name order with numbers compared as numbers: bag_2.mcap before bag_10.mcap.
bool NaturalLess(const std::string& a, const std::string& b) {
  size_t i = 0, j = 0;
  while (i < a.size() && j < b.size()) {
    if (std::isdigit(static_cast<unsigned char>(a[i])) && std::isdigit(static_cast<unsigned char>(b[j]))) {
      size_t ie = i, je = j;
      while (ie < a.size() && std::isdigit(static_cast<unsigned char>(a[ie]))) ++ie;
      while (je < b.size() && std::isdigit(static_cast<unsigned char>(b[je]))) ++je;
      const std::string na = a.substr(i, ie - i), nb = b.substr(j, je - j);
      if (na.size() != nb.size()) return na.size() < nb.size();
      if (na != nb) return na < nb;
      i = ie, j = je;
    } else {
      if (a[i] != b[j]) return a[i] < b[j];
      ++i, ++j;
    }
  }
  return a.size() - i < b.size() - j;
}

std::vector<std::string> StorageFilesIn(const fs::path& dir) {
  std::vector<std::string> mcap, db3;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir, ec)) {
    if (!e.is_regular_file()) continue;
    const std::string ext = e.path().extension().string();
    if (ext == ".mcap") mcap.push_back(e.path().filename().string());
    if (ext == ".db3") db3.push_back(e.path().filename().string());
  }
  std::vector<std::string>& files = mcap.empty() ? db3 : mcap;
  std::sort(files.begin(), files.end(), NaturalLess);
  return files;
}

}  // namespace

bool IsRos2Bag(const std::string& path) {
  std::error_code ec;
  if (fs::is_directory(path, ec)) {
    return fs::is_regular_file(fs::path(path) / "metadata.yaml", ec) || !StorageFilesIn(path).empty();
  }
  if (!fs::is_regular_file(path, ec)) return false;
  if (fs::path(path).filename() == "metadata.yaml") return true;
  return StorageOfFile(path) != Storage::kUnknown;
}

// One storage file: a stream of messages on the wanted topics in receive order.
class Ros2BagBackend::Source {
 public:
  virtual ~Source() = default;
  virtual std::vector<Ros2TopicInfo> Topics() const = 0;
  virtual std::vector<std::string> Compressions() const = 0;
  virtual void Start(const std::vector<std::string>& topics) = 0;
  virtual bool Next(RawBagMessage* m) = 0;
};

namespace {

class McapSource : public Ros2BagBackend::Source {
 public:
  McapSource(const std::string& path, const std::map<std::string, std::string>& types) : reader_(path) {
    std::map<std::string, size_t> index;
    std::map<uint16_t, size_t> of_channel;
    for (const auto& c : reader_.channels()) {
      auto [it, added] = index.emplace(c.topic, topics_.size());
      if (added) {
        Ros2TopicInfo t;
        t.summary.name = c.topic;
        const McapSchema* schema = reader_.FindSchema(c.schema_id);
        const auto known = types.find(c.topic);
        t.summary.type = schema ? schema->name : known != types.end() ? known->second : "";
        t.serialization_format = c.message_encoding;
        topics_.push_back(t);
      }
      of_channel[c.id] = it->second;
    }
    for (const auto& m : reader_.messages()) {
      TopicSummary& t = topics_[of_channel[m.channel_id]].summary;
      if (t.message_count++ == 0) t.first_stamp_ns = int64_t(m.log_time_ns);
      t.last_stamp_ns = int64_t(m.log_time_ns);
    }
  }
  const McapReader& reader() const { return reader_; }
  std::vector<Ros2TopicInfo> Topics() const override { return topics_; }
  std::vector<std::string> Compressions() const override {
    std::vector<std::string> out;
    for (const auto& c : reader_.chunks()) out.push_back(c.compression.empty() ? "none" : c.compression);
    return out;
  }
  void Start(const std::vector<std::string>& topics) override {
    wanted_.assign(65536, nullptr);
    for (const auto& c : reader_.channels()) {
      if (std::find(topics.begin(), topics.end(), c.topic) != topics.end()) wanted_[c.id] = &c.topic;
    }
    next_ = 0;
  }
  bool Next(RawBagMessage* m) override {
    const auto& messages = reader_.messages();
    while (next_ < messages.size() && !wanted_[messages[next_].channel_id]) ++next_;
    if (next_ >= messages.size()) return false;
    const McapMessageRef& ref = messages[next_++];
    const McapReader::Message msg = reader_.Read(ref);
    *m = RawBagMessage{wanted_[ref.channel_id], int64_t(ref.log_time_ns), msg.data, uint32_t(msg.size)};
    return true;
  }

 private:
  McapReader reader_;
  std::vector<Ros2TopicInfo> topics_;
  std::vector<const std::string*> wanted_;
  size_t next_ = 0;
};

class Db3Source : public Ros2BagBackend::Source {
 public:
  explicit Db3Source(const std::string& path, bool message_zstd) : reader_(path), message_zstd_(message_zstd) {}
  std::vector<Ros2TopicInfo> Topics() const override {
    std::vector<Ros2TopicInfo> out;
    for (const auto& t : reader_.topics()) {
      Ros2TopicInfo info;
      info.summary = {t.name, t.type, t.message_count, t.first_ns, t.last_ns};
      info.serialization_format = t.serialization_format;
      out.push_back(info);
    }
    return out;
  }
  std::vector<std::string> Compressions() const override {
    return {message_zstd_ ? "zstd (per message)" : "none"};
  }
  void Start(const std::vector<std::string>& topics) override {
    std::vector<int64_t> ids;
    for (const auto& t : reader_.topics()) {
      if (std::find(topics.begin(), topics.end(), t.name) != topics.end()) ids.push_back(t.id);
    }
    reader_.Start(ids);
  }
  bool Next(RawBagMessage* m) override {
    int64_t id = 0, ts = 0;
    const uint8_t* data = nullptr;
    size_t size = 0;
    if (!reader_.Next(&id, &ts, &data, &size)) return false;
    const std::string* topic = nullptr;
    for (const auto& t : reader_.topics()) {
      if (t.id == id) topic = &t.name;
    }
    *m = RawBagMessage{topic, ts, data, uint32_t(size)};
    return true;
  }

 private:
  Db3Reader reader_;
  bool message_zstd_;
};

}  // namespace

Ros2BagBackend::Ros2BagBackend(const std::string& path) : path_(path) {
  std::error_code ec;
  if (!fs::exists(path, ec)) throw Error(path + ": no such file");
  fs::path dir;
  std::vector<std::string> files;
  Ros2BagMetadata meta;
  bool have_meta = false;
  if (fs::is_directory(path, ec) || fs::path(path).filename() == "metadata.yaml") {
    dir = fs::is_directory(path, ec) ? fs::path(path) : fs::path(path).parent_path();
    const fs::path yaml = dir / "metadata.yaml";
    if (fs::is_regular_file(yaml, ec)) {
      meta = ReadRos2Metadata(yaml.string());
      have_meta = true;
      files = meta.relative_file_paths;
      if (files.empty()) throw Error(yaml.string() + ": relative_file_paths lists no files");
      for (const auto& f : files) {
        if (!fs::is_regular_file(dir / f, ec)) {
          throw Error(yaml.string() + ": lists " + f + ", which is " +
                      (fs::is_directory(dir / f, ec) ? "a directory, not a file, in " : "missing from ") +
                      dir.string());
        }
      }
    } else {
      files = StorageFilesIn(dir);
      if (files.empty()) throw Error(path + ": not a ROS2 bag (no metadata.yaml and no .mcap or .db3 files)");
      notes_.push_back("no metadata.yaml: read the " + std::to_string(files.size()) + " " +
                       fs::path(files.front()).extension().string() + " file(s) in name order");
    }
  } else {
    dir = fs::path(path).parent_path();
    files = {fs::path(path).filename().string()};
    // A file of a bag folder: its metadata.yaml still says how messages are compressed.
    const fs::path yaml = dir / "metadata.yaml";
    if (fs::is_regular_file(yaml, ec)) {
      try {
        meta = ReadRos2Metadata(yaml.string());
        have_meta = std::find(meta.relative_file_paths.begin(), meta.relative_file_paths.end(), files.front()) !=
                    meta.relative_file_paths.end();
      } catch (const Error&) {
        have_meta = false;  // the file is read on its own
      }
      if (!have_meta) meta = Ros2BagMetadata();
    }
  }
  if (have_meta && meta.compression_mode == "FILE") {
    throw Error(path + ": compressed per file (" + meta.compression_format +
                "); decompress it first with `ros2 bag decompress`");
  }
  message_zstd_ = have_meta && meta.compression_mode == "MESSAGE";
  if (message_zstd_ && meta.compression_format != "zstd") {
    throw Error(path + ": unknown message compression \"" + meta.compression_format + "\" (rosbag2 uses zstd)");
  }
  std::map<std::string, std::string> types;
  for (const auto& t : meta.topics) types[t.name] = t.type;
  Storage storage = Storage::kUnknown;
  for (const auto& f : files) {
    const std::string file = (dir / f).string();
    const Storage s = StorageOfFile(file);
    if (s == Storage::kUnknown) {
      if (fs::file_size(file, ec) == 0) throw Error(file + ": empty file");
      const std::string ext = fs::path(file).extension().string();
      if (ext == ".mcap") {
        McapReader probe(file);  // throws the precise "not an MCAP file" error
      }
      throw Error(file + ": not a ROS2 bag file (neither MCAP nor sqlite3)");
    }
    if (storage != Storage::kUnknown && s != storage) throw Error(path + ": mixes MCAP and sqlite3 files");
    storage = s;
    size_bytes_ += fs::file_size(file, ec);
    if (s == Storage::kMcap) {
      auto source = std::make_unique<McapSource>(file, types);
      const McapReader& r = source->reader();
      if (!r.linear_scan_reason().empty()) {
        std::string note = file + ": read by linear scan (" + r.linear_scan_reason() + ")";
        if (r.truncated()) {
          note += "; readable up to byte " + std::to_string(r.readable_bytes()) + " of " + std::to_string(r.file_bytes());
          truncation_ = note;
        }
        notes_.push_back(note);
      }
      sources_.push_back(std::move(source));
    } else {
      sources_.push_back(std::make_unique<Db3Source>(file, message_zstd_));
    }
  }
  format_ = std::string("ROS2 bag (") + (storage == Storage::kMcap ? "MCAP" : "sqlite3") + ", " +
            std::to_string(files.size()) + (files.size() == 1 ? " file)" : " files)");
  // Topics over all files, in first-seen order.
  std::map<std::string, size_t> index;
  for (const auto& s : sources_) {
    for (const auto& t : s->Topics()) {
      auto [it, added] = index.emplace(t.summary.name, topics_.size());
      if (added) {
        topics_.push_back(t);
        topics_.back().summary.message_count = 0;
      }
      Ros2TopicInfo& all = topics_[it->second];
      if (all.summary.type.empty()) all.summary.type = t.summary.type;
      if (t.summary.message_count == 0) continue;
      if (all.summary.message_count == 0) {
        all.summary.first_stamp_ns = t.summary.first_stamp_ns;
        all.summary.last_stamp_ns = t.summary.last_stamp_ns;
      }
      all.summary.first_stamp_ns = std::min(all.summary.first_stamp_ns, t.summary.first_stamp_ns);
      all.summary.last_stamp_ns = std::max(all.summary.last_stamp_ns, t.summary.last_stamp_ns);
      all.summary.message_count += t.summary.message_count;
    }
  }
}

Ros2BagBackend::~Ros2BagBackend() = default;

std::vector<TopicSummary> Ros2BagBackend::Topics() {
  std::vector<TopicSummary> out;
  for (const auto& t : topics_) out.push_back(t.summary);
  return out;
}

std::vector<std::string> Ros2BagBackend::Compressions() {
  std::vector<std::string> out;
  for (const auto& s : sources_) {
    for (auto& c : s->Compressions()) out.push_back(std::move(c));
  }
  return out;
}

void Ros2BagBackend::Start(const std::vector<std::string>& topics) {
  has_head_.assign(sources_.size(), false);
  heads_.assign(sources_.size(), RawBagMessage{});
  for (size_t i = 0; i < sources_.size(); ++i) {
    sources_[i]->Start(topics);
    has_head_[i] = sources_[i]->Next(&heads_[i]);
  }
  last_ = -1;
}

// A k-way merge on receive time: split files normally follow one another,
// but nothing in rosbag2 forbids overlap. The head handed out last is only
// replaced now, so that its bytes stayed valid until this call.
bool Ros2BagBackend::Next(RawBagMessage* m) {
  if (last_ >= 0) has_head_[last_] = sources_[last_]->Next(&heads_[last_]);
  int best = -1;
  for (size_t i = 0; i < sources_.size(); ++i) {
    if (has_head_[i] && (best < 0 || heads_[i].receive_ns < heads_[best].receive_ns)) best = int(i);
  }
  last_ = best;
  if (best < 0) return false;
  *m = heads_[best];
  if (message_zstd_) {
    try {
      buffer_ = decompressor_.DecompressZstdFrame(m->data, m->size);
    } catch (const Error& e) {
      throw Error(path_ + ": " + *m->topic + ": message at " + std::to_string(m->receive_ns) + " ns: " + e.what());
    }
    m->data = buffer_.data();
    m->size = uint32_t(buffer_.size());
  }
  return true;
}

}  // namespace forestinv::io
