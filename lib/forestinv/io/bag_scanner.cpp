#include "forestinv/io/bag_scanner.hpp"

#include <bzlib.h>
#include <roslz4/lz4s.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/partitioner.h>

#include <algorithm>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>

#include "forestinv/core/error.hpp"
#include "forestinv/io/mcap_compression.hpp"

namespace forestinv::io {
namespace {

constexpr char kMagic[] = "#ROSBAG V2.0\n";
constexpr size_t kMagicSize = sizeof(kMagic) - 1;
constexpr size_t kCachedChunks = 3;

// Record op codes (Bags/Format/2.0).
constexpr uint8_t kOpMessageData = 0x02;
constexpr uint8_t kOpFileHeader = 0x03;
constexpr uint8_t kOpIndexData = 0x04;
constexpr uint8_t kOpChunk = 0x05;
constexpr uint8_t kOpChunkInfo = 0x06;
constexpr uint8_t kOpConnection = 0x07;

using Fields = std::map<std::string, std::string>;

// A header is a sequence of (uint32 length, "name=value"); values are binary.
bool ParseFields(const uint8_t* p, uint64_t len, Fields* fields) {
  fields->clear();
  uint64_t at = 0;
  while (at < len) {
    if (len - at < 4) return false;
    uint32_t n;
    std::memcpy(&n, p + at, 4);
    at += 4;
    if (n > len - at) return false;
    const char* s = reinterpret_cast<const char*>(p + at);
    const char* eq = static_cast<const char*>(std::memchr(s, '=', n));
    if (eq == nullptr) return false;
    (*fields)[std::string(s, eq)] = std::string(eq + 1, s + n);
    at += n;
  }
  return true;
}

template <typename T>
bool Get(const Fields& fields, const std::string& name, T* value) {
  const auto it = fields.find(name);
  if (it == fields.end() || it->second.size() != sizeof(T)) return false;
  std::memcpy(value, it->second.data(), sizeof(T));
  return true;
}

std::string GetString(const Fields& fields, const std::string& name) {
  const auto it = fields.find(name);
  return it == fields.end() ? std::string() : it->second;
}

int64_t GetTime(const Fields& fields, const std::string& name) {
  uint32_t t[2] = {0, 0};  // sec, nsec
  Get(fields, name, &t);
  return int64_t(t[0]) * 1000000000 + t[1];
}

uint8_t Op(const Fields& fields) {
  uint8_t op = 0;
  Get(fields, "op", &op);
  return op;
}

bool ReadAt(std::ifstream& in, uint64_t pos, uint64_t n, void* out) {
  in.clear();
  in.seekg(std::streamoff(pos));
  in.read(static_cast<char*>(out), std::streamsize(n));
  return uint64_t(in.gcount()) == n;
}

// One record read from the file: its header fields and where its data lies.
struct FileRecord {
  Fields fields;
  uint64_t data_pos = 0;
  uint32_t data_len = 0;
  uint64_t end = 0;
};

// Reads the record header at `pos`; returns a reason on failure ("" on success).
std::string ReadRecord(std::ifstream& in, uint64_t pos, uint64_t file_size, FileRecord* r) {
  uint32_t header_len = 0;
  if (file_size - pos < 4 || !ReadAt(in, pos, 4, &header_len)) return "record header cut off";
  if (header_len > file_size - pos - 4) return "record header cut off";
  std::vector<uint8_t> header(header_len);
  if (!ReadAt(in, pos + 4, header_len, header.data())) return "record header cut off";
  if (!ParseFields(header.data(), header_len, &r->fields)) return "malformed record header";
  const uint64_t len_pos = pos + 4 + header_len;
  if (file_size - len_pos < 4 || !ReadAt(in, len_pos, 4, &r->data_len)) return "record data cut off";
  r->data_pos = len_pos + 4;
  if (r->data_len > file_size - r->data_pos) return "record data cut off";
  r->end = r->data_pos + r->data_len;
  return "";
}

BagConnection ParseConnection(const Fields& header, const uint8_t* data, uint32_t len) {
  BagConnection c;
  Get(header, "conn", &c.id);
  c.topic = GetString(header, "topic");
  Fields info;
  if (ParseFields(data, len, &info)) {
    c.type = GetString(info, "type");
    c.md5sum = GetString(info, "md5sum");
    c.message_definition = GetString(info, "message_definition");
  }
  return c;
}

// No LZ4 block expands more than 255 times (each extra byte of a match length
// adds at most 255 bytes of output), plus room for the frame around it. A
// chunk header that declares more is damaged, and trusting it would allocate
// up to 4 GiB for a few bytes of file.
constexpr uint64_t kLz4MaxRatio = 255;
constexpr uint64_t kLz4FrameSlack = 64 * 1024;

// bzip2 has no such bound (runs of equal bytes compress almost without
// limit), so its output grows as the stream produces it, up to the declared size.
std::string DecompressBz2(std::vector<uint8_t>& in, uint32_t declared, std::vector<uint8_t>* out) {
  bz_stream s{};
  if (BZ2_bzDecompressInit(&s, 0, 0) != BZ_OK) return "bz2 init failed";
  s.next_in = reinterpret_cast<char*>(in.data());
  s.avail_in = unsigned(in.size());
  out->resize(std::min<uint64_t>(declared, std::max<uint64_t>(1 << 20, 4 * in.size())));
  uint64_t produced = 0;
  int rc = BZ_OK;
  while (rc == BZ_OK) {
    if (produced == out->size()) {
      if (out->size() == declared) break;  // full, yet the stream goes on
      out->resize(std::min<uint64_t>(declared, 2 * out->size()));
    }
    s.next_out = reinterpret_cast<char*>(out->data() + produced);
    s.avail_out = unsigned(out->size() - produced);
    rc = BZ2_bzDecompress(&s);
    produced = out->size() - s.avail_out;
    if (rc == BZ_OK && s.avail_in == 0 && s.avail_out > 0) break;  // input used up before the end
  }
  BZ2_bzDecompressEnd(&s);
  if (rc != BZ_STREAM_END) return rc == BZ_OK ? "bz2 stream does not end where the chunk says" : "bz2 error " + std::to_string(rc);
  if (produced != declared) return "decompressed size differs from the chunk header";
  return "";
}

// Decompresses a chunk's data into `out` (`declared` bytes, from its header);
// returns the reason when it cannot, before allocating what the header
// cannot honestly hold.
std::string Decompress(const std::string& compression, std::vector<uint8_t>& in, uint32_t declared,
                       std::vector<uint8_t>* out) {
  if (compression == "none") {
    if (in.size() != declared) return "uncompressed chunk size mismatch";
    *out = in;
    return "";
  }
  if (compression == "bz2") return DecompressBz2(in, declared, out);
  if (compression != "lz4") return "unknown compression '" + compression + "'";
  if (declared > kLz4MaxRatio * in.size() + kLz4FrameSlack) {
    return "declares " + std::to_string(declared) + " bytes uncompressed from " + std::to_string(in.size()) +
           ", more than LZ4 can expand to";
  }
  out->assign(declared, 0);
  unsigned int out_size = declared;
  const int rc = roslz4_buffToBuffDecompress(reinterpret_cast<char*>(in.data()), unsigned(in.size()),
                                             reinterpret_cast<char*>(out->data()), &out_size);
  if (rc != ROSLZ4_OK) return "lz4 error " + std::to_string(rc);
  if (out_size != declared) return "decompressed size differs from the chunk header";
  return "";
}

// Decompresses a chunk for IndexedRecordProblem's look at its records, which
// rosbag then reads (and checks) again. An LZ4 chunk is decoded without its
// content checksum: rosbag's own decompression verifies it, and roslz4
// spent more on that checksum than on the decoding (the 20k-point survey's
// 326 MB: 0.28 s, most of the stage's 0.45 s opening; liblz4 without it 0.074 s).
// liblz4 reads roslz4's frames (the LZ4 frame format); a chunk it refuses
// gets roslz4's verdict, so the check refuses nothing rosbag would read.
std::string DecompressToCheck(const std::string& compression, std::vector<uint8_t>& in, uint32_t declared,
                              Decompressor& lz4, std::vector<uint8_t>* out) {
  if (compression != "lz4" || declared > kLz4MaxRatio * in.size() + kLz4FrameSlack) {
    return Decompress(compression, in, declared, out);
  }
  out->resize(declared);
  try {
    lz4.Decompress("lz4", in.data(), in.size(), out->data(), declared, /*verify_checksum=*/false);
  } catch (const Error&) {
    return Decompress(compression, in, declared, out);
  }
  return "";
}

// A chunk info record of the index: where its chunk is, and how many
// connections (index data records after the chunk) it has.
struct ChunkInfo {
  uint64_t chunk_pos = 0;
  uint32_t connections = 0;
};

// The chunk info records of an indexed bag, up to the first unreadable record.
std::vector<ChunkInfo> ReadChunkInfos(std::ifstream& in, const BagFileHead& head) {
  std::vector<ChunkInfo> infos;
  if (!head.IndexInFile()) return infos;
  FileRecord r;
  for (uint64_t pos = head.index_pos; pos < head.file_size; pos = r.end) {
    if (!ReadRecord(in, pos, head.file_size, &r).empty()) break;
    ChunkInfo info;
    if (Op(r.fields) == kOpChunkInfo && Get(r.fields, "chunk_pos", &info.chunk_pos)) {
      Get(r.fields, "count", &info.connections);
      infos.push_back(info);
    }
  }
  return infos;
}

// An index data record (version 1) entry: uint32 sec, nsec, and the offset of
// the message record in its chunk.
constexpr uint64_t kIndexEntryBytes = 12;
// A chunk info record's entry: uint32 connection id and its message count.
constexpr uint64_t kChunkInfoEntryBytes = 8;

// The bytes of one chunk as rosbag holds them to read its records: an
// uncompressed chunk's from the file, a compressed chunk's decompressed here.
struct ChunkBytes {
  std::ifstream* file = nullptr;
  uint64_t file_pos = 0;                        // of the chunk's data, when read from the file
  const std::vector<uint8_t>* bytes = nullptr;  // decompressed, else nullptr
  uint64_t size = 0;
  bool Read(uint64_t pos, uint64_t n, void* out) const {
    if (pos > size || n > size - pos) return false;
    if (bytes == nullptr) return ReadAt(*file, file_pos + pos, n, out);
    if (n > 0) std::memcpy(out, bytes->data() + pos, n);  // `out` is null for an empty header
    return true;
  }
};

// Why the message record the index puts at `offset` of a chunk is not one
// rosbag can read within it; "" when it is. rosbag reads it from its chunk
// buffer without a bounds check: the header at the length the record declares,
// every field at the length the header declares (ros::Header::parse), then the
// data at the length the record declares. (It would skip a connection record
// found there, but takes the connection header after it for the next record,
// which no v2.0 bag holds: a record that is not a message is refused.)
std::string IndexedRecordProblemAt(const ChunkBytes& chunk, uint64_t offset) {
  uint32_t header_len = 0, data_len = 0;
  if (chunk.size < 8 || offset > chunk.size - 8) return "lies past its end";
  if (!chunk.Read(offset, 4, &header_len) || header_len > chunk.size - offset - 8) {
    return "has a header running past its end";
  }
  std::vector<uint8_t> header(header_len);
  Fields fields;
  if (!chunk.Read(offset + 4, header_len, header.data()) || !ParseFields(header.data(), header_len, &fields)) {
    return "has a malformed header";
  }
  if (Op(fields) != kOpMessageData) return "is no message record (op " + std::to_string(int(Op(fields))) + ")";
  const uint64_t data_pos = offset + 8 + header_len;
  if (!chunk.Read(offset + 4 + header_len, 4, &data_len) || data_len > chunk.size - data_pos) {
    return "declares " + std::to_string(data_len) + " bytes of data, past its end";
  }
  return "";
}

}  // namespace

BagFileHead ReadBagFileHead(const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) throw Error(path + ": no such file");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(path + ": cannot open for reading");
  BagFileHead head;
  head.file_size = std::filesystem::file_size(path, ec);
  char start[kMagicSize] = {};
  const uint64_t n = std::min<uint64_t>(kMagicSize, head.file_size);
  ReadAt(in, 0, n, start);
  for (uint64_t i = 0; i < n && start[i] != '\n'; ++i) {
    head.magic += (start[i] >= 32 && start[i] < 127) ? start[i] : '.';
  }
  head.is_bag = n == kMagicSize && std::memcmp(start, kMagic, kMagicSize) == 0;
  if (!head.is_bag) return head;
  FileRecord r;
  if (ReadRecord(in, kMagicSize, head.file_size, &r).empty() && Op(r.fields) == kOpFileHeader) {
    Get(r.fields, "index_pos", &head.index_pos);
    Get(r.fields, "conn_count", &head.conn_count);
    Get(r.fields, "chunk_count", &head.chunk_count);
  }
  return head;
}

std::vector<BagChunkHead> ReadChunkHeads(const std::string& path, const BagFileHead& head) {
  std::vector<BagChunkHead> result;
  std::ifstream in(path, std::ios::binary);
  FileRecord r;
  for (const ChunkInfo& info : ReadChunkInfos(in, head)) {
    if (ReadRecord(in, info.chunk_pos, head.file_size, &r).empty() && Op(r.fields) == kOpChunk) {
      BagChunkHead c;
      c.compression = GetString(r.fields, "compression");
      Get(r.fields, "size", &c.uncompressed_size);
      result.push_back(c);
    }
  }
  return result;
}

std::vector<std::string> ReadChunkCompressions(const std::string& path, const BagFileHead& head) {
  std::vector<std::string> result;
  for (const BagChunkHead& c : ReadChunkHeads(path, head)) result.push_back(c.compression);
  return result;
}

std::string IndexProblem(const std::string& path, const BagFileHead& head) {
  std::ifstream in(path, std::ios::binary);
  FileRecord r;
  struct Info {
    uint64_t chunk_pos;
    uint32_t connections;
  };
  std::vector<Info> infos;
  uint32_t connections = 0;
  for (uint64_t pos = head.index_pos; pos < head.file_size; pos = r.end) {
    const std::string problem = ReadRecord(in, pos, head.file_size, &r);
    if (!problem.empty()) return problem + " in the index at byte " + std::to_string(pos);
    const uint8_t op = Op(r.fields);
    Info info{0, 0};
    if (op == kOpConnection) {
      // Its data is a header too (type, md5sum, message_definition), which
      // rosbag parses as it does the record's own, trusting every field length
      // in it (ros::Header::parse: a field of 31092 bytes in 3211 bytes of data
      // read past rosbag's buffer, rosbag_reader_fuzz).
      std::vector<uint8_t> data(r.data_len);
      Fields connection;
      if (!ReadAt(in, r.data_pos, r.data_len, data.data()) || !ParseFields(data.data(), r.data_len, &connection)) {
        return "malformed connection header in the index at byte " + std::to_string(pos);
      }
      ++connections;
    } else if (op == kOpChunkInfo && Get(r.fields, "chunk_pos", &info.chunk_pos) &&
               Get(r.fields, "count", &info.connections)) {
      // rosbag reads `count` (connection, message count) pairs after the
      // header, whatever the data length says, and the next record from where
      // they end (8 bytes more made it allocate 4 GiB for the header it found there).
      if (r.data_len != uint64_t(kChunkInfoEntryBytes) * info.connections) {
        return "chunk info in the index at byte " + std::to_string(pos) + " holds " + std::to_string(r.data_len) +
               " bytes for " + std::to_string(info.connections) + " connections";
      }
      infos.push_back(info);
    } else {
      return "unexpected record op " + std::to_string(int(op)) + " in the index at byte " + std::to_string(pos);
    }
  }
  if (connections != head.conn_count || infos.size() != head.chunk_count) {
    return "the index holds " + std::to_string(connections) + " connections and " + std::to_string(infos.size()) +
           " chunks, the header says " + std::to_string(head.conn_count) + " and " + std::to_string(head.chunk_count);
  }
  for (const Info& info : infos) {
    const std::string at = " at byte " + std::to_string(info.chunk_pos);
    if (info.chunk_pos >= head.index_pos || !ReadRecord(in, info.chunk_pos, head.file_size, &r).empty() ||
        Op(r.fields) != kOpChunk) {
      return "chunk info points at no chunk" + at;
    }
    uint32_t declared = 0;
    Get(r.fields, "size", &declared);
    const std::string compression = GetString(r.fields, "compression");
    const uint64_t bound = compression == "none" ? r.data_len
                           : compression == "lz4" ? kLz4MaxRatio * r.data_len + kLz4FrameSlack
                                                  : std::max<uint64_t>(uint64_t{64} << 20, 1000 * uint64_t(r.data_len));
    if (declared > bound) return "chunk" + at + " declares " + std::to_string(declared) + " bytes uncompressed";
    // rosbag reads one index data record per connection after the chunk.
    uint64_t pos = r.end;
    for (uint32_t k = 0; k < info.connections; ++k, pos = r.end) {
      if (!ReadRecord(in, pos, head.file_size, &r).empty() || Op(r.fields) != kOpIndexData) {
        return "chunk" + at + " lacks its index data records";
      }
    }
  }
  return "";
}

namespace {

// IndexedRecordProblem for one chunk (and the index data records after it).
std::string ChunkRecordProblem(std::ifstream& in, const BagFileHead& head, const ChunkInfo& info, Decompressor& lz4,
                               std::vector<uint8_t>& compressed, std::vector<uint8_t>& decompressed) {
  FileRecord r;
  const std::string at = " at byte " + std::to_string(info.chunk_pos);
  if (!ReadRecord(in, info.chunk_pos, head.file_size, &r).empty() || Op(r.fields) != kOpChunk) {
    return "chunk info points at no chunk" + at;
  }
  uint32_t declared = 0;
  Get(r.fields, "size", &declared);
  const std::string compression = GetString(r.fields, "compression");
  ChunkBytes chunk;
  if (compression == "none") {
    chunk.file = &in;
    chunk.file_pos = r.data_pos;
    chunk.size = r.data_len;  // rosbag reads what the record holds
  } else if (info.connections > 0) {
    // rosbag decompresses into a buffer of the declared size, and a bz2
    // stream that ends short of it leaves the rest unwritten (its bz2 path
    // checks no size); the records are checked in the bytes decompressed here.
    compressed.resize(r.data_len);
    std::string why = ReadAt(in, r.data_pos, r.data_len, compressed.data()) ? "" : "read error";
    if (why.empty()) why = DecompressToCheck(compression, compressed, declared, lz4, &decompressed);
    if (!why.empty()) return "chunk" + at + " unreadable (" + why + ")";
    chunk.bytes = &decompressed;
    chunk.size = decompressed.size();
  }
  // The index data records after the chunk, one per connection.
  uint64_t pos = r.end;
  for (uint32_t k = 0; k < info.connections; ++k, pos = r.end) {
    if (!ReadRecord(in, pos, head.file_size, &r).empty() || Op(r.fields) != kOpIndexData) {
      return "chunk" + at + " lacks its index data records";
    }
    uint32_t ver = 0, count = 0;
    Get(r.fields, "ver", &ver);
    Get(r.fields, "count", &count);
    std::vector<uint8_t> entries(r.data_len);
    if (ver != 1 || uint64_t(count) * kIndexEntryBytes != r.data_len ||
        !ReadAt(in, r.data_pos, r.data_len, entries.data())) {
      return "malformed index data record at byte " + std::to_string(pos);
    }
    for (uint32_t e = 0; e < count; ++e) {
      uint32_t offset = 0;
      std::memcpy(&offset, entries.data() + e * kIndexEntryBytes + 8, 4);
      const std::string problem = IndexedRecordProblemAt(chunk, offset);
      if (!problem.empty()) {
        return "chunk" + at + ": the message record its index puts at offset " + std::to_string(offset) + " " +
               problem;
      }
    }
  }
  return "";
}

}  // namespace

std::string IndexedRecordProblem(const std::string& path, const BagFileHead& head) {
  std::vector<ChunkInfo> infos;
  {
    std::ifstream in(path, std::ios::binary);
    infos = ReadChunkInfos(in, head);
  }
  // The chunks on every thread (each decompressed to be looked at: most of
  // a bag's opening), a run of them per thread (so its buffers are
  // allocated and faulted in once), the first problem in file order reported.
  std::vector<std::string> problems(infos.size());
  tbb::parallel_for(
      tbb::blocked_range<size_t>(0, infos.size()),
      [&](const tbb::blocked_range<size_t>& range) {
        std::ifstream in(path, std::ios::binary);
        std::vector<uint8_t> compressed, decompressed;
        Decompressor lz4;
        for (size_t c = range.begin(); c != range.end(); ++c) {
          problems[c] = ChunkRecordProblem(in, head, infos[c], lz4, compressed, decompressed);
        }
      },
      tbb::static_partitioner());
  for (const std::string& p : problems) {
    if (!p.empty()) return p;
  }
  return "";
}

std::string CompressionSummary(const std::vector<std::string>& per_chunk) {
  const std::set<std::string> kinds(per_chunk.begin(), per_chunk.end());
  if (kinds.empty()) return "none";
  if (kinds.size() == 1) return *kinds.begin();
  std::string s = "mixed:";
  for (const auto& k : kinds) s += (s.back() == ':' ? " " : ", ") + k;
  return s;
}

BagScanner::BagScanner(const std::string& path) : path_(path) {
  const BagFileHead head = ReadBagFileHead(path);
  if (!head.is_bag) {
    throw Error(path + ": not a ROS1 bag (starts with \"" + head.magic + "\", expected \"#ROSBAG V2.0\")");
  }
  file_bytes_ = head.file_size;
  file_.open(path, std::ios::binary);
  if (!file_) throw Error(path + ": cannot open for reading");
  Scan();
}

const BagConnection* BagScanner::FindConnection(uint32_t id) const {
  for (const auto& c : connections_) {
    if (c.id == id) return &c;
  }
  return nullptr;
}

void BagScanner::Scan() {
  std::ifstream& in = file_;
  std::vector<uint8_t> compressed, bytes;
  FileRecord r;
  uint64_t pos = kMagicSize;
  readable_bytes_ = pos;
  while (pos < file_bytes_) {
    const std::string problem = ReadRecord(in, pos, file_bytes_, &r);
    if (!problem.empty()) {
      stop_reason_ = problem + " at byte " + std::to_string(pos);
      break;
    }
    const uint8_t op = Op(r.fields);
    if (op == kOpChunk) {
      Chunk chunk;
      chunk.data_pos = r.data_pos;
      chunk.compressed_size = r.data_len;
      chunk.compression = GetString(r.fields, "compression");
      Get(r.fields, "size", &chunk.uncompressed_size);
      compressed.resize(r.data_len);
      std::string why = ReadAt(in, r.data_pos, r.data_len, compressed.data()) ? "" : "read error";
      if (why.empty()) why = Decompress(chunk.compression, compressed, chunk.uncompressed_size, &bytes);
      if (!why.empty()) {
        stop_reason_ = "chunk at byte " + std::to_string(pos) + " unreadable (" + why + ")";
        break;
      }
      chunks_.push_back(chunk);
      compressions_.push_back(chunk.compression);
      ParseChunkRecords(bytes, uint32_t(chunks_.size() - 1));
    } else if (op == kOpConnection || op == kOpMessageData) {
      // Outside a chunk only while a recorder was writing an uncompressed chunk
      // whose header it never got to finalise.
      std::vector<uint8_t> data(r.data_len);
      if (!ReadAt(in, r.data_pos, r.data_len, data.data())) break;
      if (op == kOpConnection) {
        const BagConnection c = ParseConnection(r.fields, data.data(), r.data_len);
        if (FindConnection(c.id) == nullptr) connections_.push_back(c);
      } else {
        Entry e;
        Get(r.fields, "conn", &e.connection_id);
        e.time_ns = GetTime(r.fields, "time");
        e.chunk = kNoChunk;
        e.offset = r.data_pos;
        e.size = r.data_len;
        entries_.push_back(e);
      }
    } else if (op != kOpFileHeader && op != kOpIndexData && op != kOpChunkInfo) {
      stop_reason_ = "unknown record op " + std::to_string(int(op)) + " at byte " + std::to_string(pos);
      break;
    }
    pos = r.end;
    readable_bytes_ = pos;
  }
  // A message whose connection record was lost cannot be interpreted.
  entries_.erase(std::remove_if(entries_.begin(), entries_.end(),
                                [&](const Entry& e) { return FindConnection(e.connection_id) == nullptr; }),
                 entries_.end());
  std::stable_sort(entries_.begin(), entries_.end(),
                   [](const Entry& a, const Entry& b) { return a.time_ns < b.time_ns; });
}

void BagScanner::ParseChunkRecords(const std::vector<uint8_t>& bytes, uint32_t chunk) {
  const uint64_t size = bytes.size();
  Fields fields;
  uint64_t pos = 0;
  while (size - pos >= 8) {
    uint32_t header_len, data_len;
    std::memcpy(&header_len, bytes.data() + pos, 4);
    if (header_len > size - pos - 8) return;
    if (!ParseFields(bytes.data() + pos + 4, header_len, &fields)) return;
    std::memcpy(&data_len, bytes.data() + pos + 4 + header_len, 4);
    const uint64_t data_pos = pos + 8 + header_len;
    if (data_len > size - data_pos) return;
    const uint8_t op = Op(fields);
    if (op == kOpConnection) {
      const BagConnection c = ParseConnection(fields, bytes.data() + data_pos, data_len);
      if (FindConnection(c.id) == nullptr) connections_.push_back(c);
    } else if (op == kOpMessageData) {
      Entry e;
      Get(fields, "conn", &e.connection_id);
      e.time_ns = GetTime(fields, "time");
      e.chunk = chunk;
      e.offset = data_pos;
      e.size = data_len;
      entries_.push_back(e);
    }
    pos = data_pos + data_len;
  }
}

const std::vector<uint8_t>& BagScanner::ChunkBytes(uint32_t chunk) {
  for (auto it = cache_.begin(); it != cache_.end(); ++it) {
    if (it->chunk == chunk) {
      cache_.splice(cache_.begin(), cache_, it);
      return cache_.front().bytes;
    }
  }
  if (cache_.size() >= kCachedChunks) cache_.pop_back();
  const Chunk& c = chunks_[chunk];
  std::vector<uint8_t> compressed(c.compressed_size);
  std::vector<uint8_t> bytes;
  std::string why = ReadAt(file_, c.data_pos, c.compressed_size, compressed.data()) ? "" : "read error";
  if (why.empty()) why = Decompress(c.compression, compressed, c.uncompressed_size, &bytes);
  // The first pass decompressed this chunk, so failing now means the file changed.
  if (!why.empty()) throw Error(path_ + ": chunk at byte " + std::to_string(c.data_pos) + ": " + why);
  cache_.push_front(Cached{chunk, std::move(bytes)});
  return cache_.front().bytes;
}

std::pair<const uint8_t*, uint32_t> BagScanner::Read(const Entry& entry) {
  if (entry.chunk == kNoChunk) {
    file_buffer_.resize(entry.size);
    if (!ReadAt(file_, entry.offset, entry.size, file_buffer_.data())) {
      throw Error(path_ + ": cannot read message at byte " + std::to_string(entry.offset));
    }
    return {file_buffer_.data(), entry.size};
  }
  const std::vector<uint8_t>& bytes = ChunkBytes(entry.chunk);
  return {bytes.data() + entry.offset, entry.size};
}

}  // namespace forestinv::io
