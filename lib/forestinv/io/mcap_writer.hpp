#pragma once
// Writes MCAP files (https://mcap.dev/spec): chunked, each chunk compressed
// (none, zstd, lz4) with its CRC-32 and followed by its message index
// records, then a summary section (schemas, channels, statistics, chunk
// indexes), summary offsets and the footer. Schema and channel records go
// into the chunk where the channel's first message is, so that a linear
// reader meets them first. Options produce the files the reader must cope
// with (no summary, no CRC, tiny chunks).
#include <cstdint>
#include <fstream>
#include <map>
#include <string>
#include <vector>

namespace forestinv::io {

struct McapWriterOptions {
  std::string compression = "zstd";     // "" (none), "zstd" or "lz4"
  uint64_t chunk_size_bytes = 1 << 20;  // a chunk is closed once its records reach this
  bool write_summary = true;            // false: footer with summary_start = 0
  bool write_crcs = true;               // false: CRC fields are 0 (not available)
  std::string profile = "ros2";
  std::string library = "forestinv";
};

class McapWriter {
 public:
  // Creates (or replaces) `path`; throws Error naming it.
  McapWriter(const std::string& path, const McapWriterOptions& options);
  // Closes the file if Close() was not called; never throws.
  ~McapWriter();
  McapWriter(const McapWriter&) = delete;
  McapWriter& operator=(const McapWriter&) = delete;

  // Ids start at 1 (0 means "no schema").
  uint16_t AddSchema(const std::string& name, const std::string& encoding, const std::string& data);
  uint16_t AddChannel(uint16_t schema_id, const std::string& topic, const std::string& message_encoding,
                      const std::map<std::string, std::string>& metadata = {});
  void Write(uint16_t channel_id, uint64_t log_time_ns, uint64_t publish_time_ns, const uint8_t* data,
             size_t size);
  // Flushes the last chunk, writes the summary and footer. Further calls do nothing.
  void Close();

  uint64_t MessagesWritten() const { return message_count_; }

 private:
  struct Schema {
    std::string name, encoding, data;
  };
  struct Channel {
    uint16_t schema_id;
    std::string topic, encoding;
    std::map<std::string, std::string> metadata;
    bool written = false;  // its record (and its schema's) is in the data section
  };
  void FlushChunk();
  void Emit(const std::vector<uint8_t>& bytes);

  std::string path_;
  McapWriterOptions options_;
  std::ofstream out_;
  uint64_t pos_ = 0;
  bool closed_ = false;
  std::vector<Schema> schemas_;
  std::vector<Channel> channels_;
  std::vector<bool> schema_written_;
  // The open chunk: its records, time range and per-channel (log time, offset) index.
  std::vector<uint8_t> chunk_;
  uint64_t chunk_start_ns_ = 0, chunk_end_ns_ = 0;
  std::map<uint16_t, std::vector<std::pair<uint64_t, uint64_t>>> chunk_index_;
  std::vector<uint8_t> chunk_indexes_;  // Chunk Index records for the summary
  uint32_t chunk_count_ = 0;
  uint64_t message_count_ = 0, start_ns_ = 0, end_ns_ = 0;
  std::map<uint16_t, uint64_t> channel_counts_;
  std::vector<uint32_t> sequence_;
};

}  // namespace forestinv::io
