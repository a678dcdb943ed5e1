#pragma once
// A linear reader of the ROS bag v2.0 record format, for bags whose index is
// missing (a recording that was killed, a copy cut short), which rosbag cannot
// open. It walks the records from the start, decompresses each complete chunk
// (none, bz2, lz4), rebuilds the connections and a time-ordered message index,
// and stops cleanly at the first record that is cut off. It knows nothing of
// message types: it hands out serialized bytes.
// Format: http://wiki.ros.org/Bags/Format/2.0
#include <cstdint>
#include <fstream>
#include <list>
#include <string>
#include <utility>
#include <vector>

namespace forestinv::io {

struct BagConnection {
  uint32_t id = 0;
  std::string topic, type, md5sum, message_definition;
};

// The magic line and the file header record.
struct BagFileHead {
  bool is_bag = false;  // starts with "#ROSBAG V2.0"
  std::string magic;    // what the file starts with, printable, for messages
  uint64_t file_size = 0;
  uint64_t index_pos = 0;  // 0 until the recorder closed the bag
  uint32_t conn_count = 0, chunk_count = 0;
  // Whether the index the header points at can be there at all.
  bool IndexInFile() const { return index_pos > 0 && index_pos < file_size; }
};

// Throws Error "<path>: no such file" or "<path>: cannot read ..."; a file that
// is not a v2.0 bag returns is_bag = false.
BagFileHead ReadBagFileHead(const std::string& path);

// The header of every chunk of an indexed bag, from its chunk info records
// and the chunk headers they point at (without reading chunk data).
struct BagChunkHead {
  std::string compression;
  uint32_t uncompressed_size = 0;  // as declared
};
std::vector<BagChunkHead> ReadChunkHeads(const std::string& path, const BagFileHead& head);
// Their compressions.
std::vector<std::string> ReadChunkCompressions(const std::string& path, const BagFileHead& head);

// Why the index of a closed bag cannot be handed to rosbag_storage, which
// trusts its lengths (a damaged connection record header made it allocate
// 2.3 GB: rosbag_reader_fuzz); "" when every index record, chunk header and
// chunk index record lies within the file, declares sizes its chunk can hold
// and has headers whose fields lie within them (a connection record's data is
// one: its type, md5sum and message definition).
std::string IndexProblem(const std::string& path, const BagFileHead& head);

// Why a message record the index of a bag (one IndexProblem finds sound)
// points at does not lie within its chunk, which rosbag_storage trusts too (it
// allocated the 4 GB a damaged record declared: rosbag_reader_fuzz); "" when
// every one fits: its header, every field in it and its data. A record in an
// uncompressed chunk is read from the file; a compressed chunk is decompressed
// first (once more than rosbag will), which fails unless it yields exactly the
// size its header declares (rosbag's bz2 path leaves the rest of its buffer
// unwritten).
std::string IndexedRecordProblem(const std::string& path, const BagFileHead& head);

// "bz2", "lz4", "none", or "mixed: bz2, none" (sorted), "none" when empty.
std::string CompressionSummary(const std::vector<std::string>& per_chunk);

class BagScanner {
 public:
  struct Entry {
    uint32_t connection_id = 0;
    int64_t time_ns = 0;  // receive time recorded in the bag
    uint32_t chunk = 0;   // index into the chunks read, or kNoChunk
    uint64_t offset = 0;  // of the message data, in the chunk (or the file)
    uint32_t size = 0;    // serialized message bytes
  };
  static constexpr uint32_t kNoChunk = 0xffffffffu;

  // Reads the whole readable part of the file. Throws Error only when the file
  // cannot be opened or is not a bag.
  explicit BagScanner(const std::string& path);

  const std::vector<BagConnection>& connections() const { return connections_; }
  const BagConnection* FindConnection(uint32_t id) const;
  // Every message found, sorted by receive time (stable: file order on ties).
  const std::vector<Entry>& entries() const { return entries_; }
  const std::vector<std::string>& chunk_compressions() const { return compressions_; }
  uint64_t readable_bytes() const { return readable_bytes_; }  // end of the last whole record
  uint64_t file_bytes() const { return file_bytes_; }
  // Why reading stopped before the end of the file; "" when it reached the end.
  const std::string& stop_reason() const { return stop_reason_; }

  // The serialized message of `entry`; the bytes stay valid until the next call.
  std::pair<const uint8_t*, uint32_t> Read(const Entry& entry);

 private:
  struct Chunk {
    uint64_t data_pos = 0;
    uint32_t compressed_size = 0, uncompressed_size = 0;
    std::string compression;
  };
  struct Cached {
    uint32_t chunk;
    std::vector<uint8_t> bytes;
  };
  void Scan();
  void ParseChunkRecords(const std::vector<uint8_t>& bytes, uint32_t chunk);
  const std::vector<uint8_t>& ChunkBytes(uint32_t chunk);

  std::string path_;
  std::ifstream file_;
  uint64_t file_bytes_ = 0, readable_bytes_ = 0;
  std::string stop_reason_;
  std::vector<BagConnection> connections_;
  std::vector<Chunk> chunks_;
  std::vector<std::string> compressions_;
  std::vector<Entry> entries_;
  // Messages sorted by time hop between neighbouring chunks where their time
  // ranges overlap; a few decompressed chunks avoid decompressing them twice.
  std::list<Cached> cache_;
  std::vector<uint8_t> file_buffer_;
};

}  // namespace forestinv::io
