#pragma once
// A reader of MCAP files (https://mcap.dev/spec) that hands out message bytes
// in log-time order; it knows nothing of message types. A file with a summary
// section is indexed from its chunk index and message index records without
// decompressing anything; a file without one (no footer: a recording that was
// killed; or written without a summary) is read by a linear scan of its
// records up to the first one that is cut off, and linear_scan_reason() says
// why. Chunks (none, zstd, lz4) are decompressed on demand and their CRC-32
// checked once. The file is memory-mapped.
#include <cstdint>
#include <deque>
#include <future>
#include <list>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "forestinv/io/mcap_compression.hpp"

namespace forestinv::io {

struct McapSchema {
  uint16_t id = 0;
  std::string name;      // "sensor_msgs/msg/PointCloud2"
  std::string encoding;  // "ros2msg"
  std::string data;      // the message definition
};

struct McapChannel {
  uint16_t id = 0;
  uint16_t schema_id = 0;  // 0: no schema
  std::string topic;
  std::string message_encoding;  // "cdr"
  std::map<std::string, std::string> metadata;
};

struct McapChunk {
  uint64_t record_pos = 0;  // file offset of the Chunk record's opcode
  uint64_t records_pos = 0;  // file offset of its (compressed) records
  uint64_t compressed_size = 0, uncompressed_size = 0;
  uint32_t uncompressed_crc = 0;  // 0: not stored
  std::string compression;        // "", "zstd", "lz4"
};

// Where one message is: its Message record in a chunk's uncompressed records
// (or in the file when chunk == kNoChunk).
struct McapMessageRef {
  uint64_t log_time_ns = 0;
  uint64_t offset = 0;
  uint32_t chunk = 0;
  uint16_t channel_id = 0;
};

class McapReader {
 public:
  static constexpr uint32_t kNoChunk = 0xffffffffu;

  // Maps and indexes the file. Throws Error "<path>: ..." when it cannot be
  // opened, is not MCAP (bad magic), or a record or chunk is corrupt.
  explicit McapReader(const std::string& path);
  ~McapReader();
  McapReader(const McapReader&) = delete;
  McapReader& operator=(const McapReader&) = delete;

  const std::string& path() const { return path_; }
  const std::string& profile() const { return profile_; }  // "ros2"
  const std::vector<McapChannel>& channels() const { return channels_; }
  const McapChannel* FindChannel(uint16_t id) const;
  const McapSchema* FindSchema(uint16_t id) const;
  const std::vector<McapChunk>& chunks() const { return chunks_; }
  // Every message, sorted by log time (file order on ties).
  const std::vector<McapMessageRef>& messages() const { return messages_; }
  uint64_t file_bytes() const { return size_; }
  // "" when the summary indexed the file; else why it was scanned linearly.
  const std::string& linear_scan_reason() const { return linear_scan_reason_; }
  // Set when the linear scan stopped at a record cut off before the end.
  bool truncated() const { return truncated_; }
  uint64_t readable_bytes() const { return readable_bytes_; }

  struct Message {
    uint32_t sequence = 0;
    uint64_t log_time_ns = 0, publish_time_ns = 0;
    const uint8_t* data = nullptr;  // valid until the next Read()
    size_t size = 0;
  };
  // Throws Error naming the file and chunk when the chunk is corrupt.
  Message Read(const McapMessageRef& ref);

 private:
  bool ReadSummary();
  void ReadSummaryRecords(uint64_t begin, uint64_t end, std::vector<uint64_t>* chunk_index_pos);
  void LinearScan();
  void ParseChunkRecord(uint64_t record_pos, uint64_t content_size, McapChunk* chunk) const;
  void ScanRecords(const uint8_t* begin, const uint8_t* end, uint32_t chunk, uint64_t base);
  void AddSchema(McapSchema schema);
  void AddChannel(McapChannel channel);
  const uint8_t* ChunkRecords(uint32_t chunk);
  void DecodeChunk(const McapChunk& chunk, Decompressor& decompressor, std::vector<uint8_t>* out) const;
  void CheckCrc(const McapChunk& chunk, const uint8_t* records) const;
  void StartPrefetch(uint32_t next);
  bool FinishPrefetch(std::vector<uint8_t>* out, bool keep_error);
  void StopPrefetch();
  void Sort();
  [[noreturn]] void Fail(uint64_t pos, const std::string& what) const;

  std::string path_;
  int fd_ = -1;
  const uint8_t* map_ = nullptr;
  uint64_t size_ = 0;
  std::string profile_;
  std::vector<McapSchema> schemas_;
  std::vector<McapChannel> channels_;
  std::vector<McapChunk> chunks_;
  std::vector<McapMessageRef> messages_;
  std::string linear_scan_reason_;
  bool truncated_ = false;
  uint64_t readable_bytes_ = 0;
  std::vector<bool> crc_checked_;
  Decompressor decompressor_;
  // Decompressed chunks, most recent first: a time-ordered walk hops between
  // neighbouring chunks only where their time ranges overlap.
  struct Cached {
    uint32_t chunk;
    std::vector<uint8_t> bytes;
  };
  std::list<Cached> cache_;
  // The next chunks, decompressed on other threads (mcap_reader.cpp, StartPrefetch).
  static constexpr size_t kPrefetchDepth = 2;
  struct Prefetch {
    uint32_t chunk = kNoChunk;
    std::unique_ptr<Decompressor> decompressor;
    std::future<std::vector<uint8_t>> bytes;
  };
  size_t prefetch_depth_ = 1;
  std::deque<Prefetch> prefetch_;
  std::vector<std::unique_ptr<Decompressor>> idle_decompressors_;
  std::vector<std::vector<uint8_t>> spare_;  // buffers to decompress into
};

}  // namespace forestinv::io
