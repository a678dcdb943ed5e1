#include "forestinv/io/mcap_reader.hpp"

#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <thread>

#include "forestinv/core/error.hpp"
#include "forestinv/io/mcap_crc32.hpp"
#include "forestinv/io/mcap_format.hpp"

namespace forestinv::io {
namespace {

using mcap::Cursor;

// Decompressed chunks kept: enough for the overlap of neighbouring chunks.
constexpr size_t kCachedChunks = 3;

std::string Printable(const uint8_t* p, size_t n) {
  std::string s;
  for (size_t i = 0; i < n; ++i) {
    if (p[i] >= 0x20 && p[i] < 0x7f) {
      s += char(p[i]);
    } else {
      char buf[8];
      std::snprintf(buf, sizeof(buf), "\\x%02x", p[i]);
      s += buf;
    }
  }
  return s;
}

std::string Hex32(uint32_t v) {
  char buf[16];
  std::snprintf(buf, sizeof(buf), "0x%08x", v);
  return buf;
}

}  // namespace

McapReader::McapReader(const std::string& path)
    : path_(path), prefetch_depth_(std::clamp<size_t>(std::thread::hardware_concurrency(), 1, kPrefetchDepth)) {
  fd_ = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd_ < 0) throw Error(path + ": cannot open (" + std::strerror(errno) + ")");
  struct stat st;
  if (::fstat(fd_, &st) != 0) {
    ::close(fd_);
    throw Error(path + ": cannot stat (" + std::strerror(errno) + ")");
  }
  if (S_ISDIR(st.st_mode)) {
    ::close(fd_);
    throw Error(path + ": not an MCAP file (a directory)");
  }
  size_ = uint64_t(st.st_size);
  if (size_ > 0) {
    void* m = ::mmap(nullptr, size_, PROT_READ, MAP_PRIVATE, fd_, 0);
    if (m == MAP_FAILED) {
      ::close(fd_);
      throw Error(path + ": cannot map (" + std::strerror(errno) + ")");
    }
    map_ = static_cast<const uint8_t*>(m);
    ::madvise(m, size_, MADV_SEQUENTIAL);
  }
  try {
    if (size_ < mcap::kMagicSize || std::memcmp(map_, mcap::kMagic, mcap::kMagicSize) != 0) {
      throw Error(path + ": not an MCAP file (" +
                  (size_ == 0 ? std::string("empty file")
                              : "starts with \"" + Printable(map_, std::min<uint64_t>(size_, 8)) + "\"") +
                  ", expected \"\\x89MCAP0\\r\\n\")");
    }
    if (size_ >= mcap::kMagicSize + mcap::kRecordPrefix && map_[mcap::kMagicSize] == mcap::kHeader) {
      try {
        Cursor header(map_ + mcap::kMagicSize + 1, size_ - mcap::kMagicSize - 1);
        const uint64_t len = header.U64();
        const uint8_t* content = header.Take(len);
        profile_ = Cursor(content, len).String();
      } catch (const Error&) {
        // A header cut short: the linear scan reports the truncation.
      }
    }
    if (!ReadSummary()) LinearScan();
    Sort();
  } catch (...) {
    StopPrefetch();
    if (map_) ::munmap(const_cast<uint8_t*>(map_), size_);
    ::close(fd_);
    throw;
  }
}

McapReader::~McapReader() {
  StopPrefetch();  // the prefetch thread reads the mapping
  if (map_) ::munmap(const_cast<uint8_t*>(map_), size_);
  if (fd_ >= 0) ::close(fd_);
}

void McapReader::Fail(uint64_t pos, const std::string& what) const {
  throw Error(path_ + ": " + what + " (record at byte " + std::to_string(pos) + ")");
}

const McapChannel* McapReader::FindChannel(uint16_t id) const {
  for (const auto& c : channels_) {
    if (c.id == id) return &c;
  }
  return nullptr;
}

const McapSchema* McapReader::FindSchema(uint16_t id) const {
  for (const auto& s : schemas_) {
    if (s.id == id) return &s;
  }
  return nullptr;
}

void McapReader::AddSchema(McapSchema schema) {
  if (schema.id == 0 || FindSchema(schema.id)) return;  // 0 is reserved; repeats are copies
  schemas_.push_back(std::move(schema));
}

void McapReader::AddChannel(McapChannel channel) {
  if (FindChannel(channel.id)) return;
  channels_.push_back(std::move(channel));
}

namespace {

McapSchema ParseSchema(Cursor c) {
  McapSchema s;
  s.id = c.U16();
  s.name = c.String();
  s.encoding = c.String();
  s.data = c.String();  // u32 length + bytes, like a string
  return s;
}

McapChannel ParseChannel(Cursor c) {
  McapChannel ch;
  ch.id = c.U16();
  ch.schema_id = c.U16();
  ch.topic = c.String();
  ch.message_encoding = c.String();
  // A Map is prefixed with its length in bytes, not its entry count.
  const uint32_t map_bytes = c.U32();
  Cursor map(c.Take(map_bytes), map_bytes);
  while (map.Remaining() > 0) {
    std::string key = map.String();
    ch.metadata[key] = map.String();
  }
  return ch;
}

}  // namespace

// Reads the records of the summary section; fills schemas, channels and the
// positions of chunk index records.
void McapReader::ReadSummaryRecords(uint64_t begin, uint64_t end, std::vector<uint64_t>* chunk_index_pos) {
  uint64_t pos = begin;
  while (pos < end) {
    if (end - pos < mcap::kRecordPrefix) Fail(pos, "summary record cut short");
    Cursor head(map_ + pos, mcap::kRecordPrefix);
    const uint8_t op = head.U8();
    const uint64_t len = head.U64();
    if (len > end - pos - mcap::kRecordPrefix) Fail(pos, "summary record runs past the summary section");
    Cursor content(map_ + pos + mcap::kRecordPrefix, len);
    if (op == mcap::kSchema) AddSchema(ParseSchema(content));
    if (op == mcap::kChannel) AddChannel(ParseChannel(content));
    if (op == mcap::kChunkIndex) chunk_index_pos->push_back(pos);
    pos += mcap::kRecordPrefix + len;
  }
}

void McapReader::ParseChunkRecord(uint64_t record_pos, uint64_t content_size, McapChunk* chunk) const {
  Cursor c(map_ + record_pos + mcap::kRecordPrefix, content_size);
  c.U64();  // message_start_time
  c.U64();  // message_end_time
  chunk->record_pos = record_pos;
  chunk->uncompressed_size = c.U64();
  chunk->uncompressed_crc = c.U32();
  chunk->compression = c.String();
  chunk->compressed_size = c.U64();
  chunk->records_pos = record_pos + mcap::kRecordPrefix + c.Offset();
  c.Take(chunk->compressed_size);
}

// The summary's chunk index says where each chunk's message index records
// are; they give every message's log time and offset without decompressing.
bool McapReader::ReadSummary() {
  const uint64_t tail = mcap::kRecordPrefix + mcap::kFooterContent + mcap::kMagicSize;
  const uint64_t footer_pos = size_ >= mcap::kMagicSize + tail ? size_ - tail : 0;
  if (footer_pos == 0 || std::memcmp(map_ + size_ - mcap::kMagicSize, mcap::kMagic, mcap::kMagicSize) != 0 ||
      map_[footer_pos] != mcap::kFooter) {
    linear_scan_reason_ = "no footer at the end of the file (a recording cut short?)";
    return false;
  }
  Cursor footer(map_ + footer_pos + 1, mcap::kRecordPrefix - 1 + mcap::kFooterContent);
  const uint64_t footer_len = footer.U64();
  const uint64_t summary_start = footer.U64();
  const uint64_t summary_offset_start = footer.U64();
  const uint32_t summary_crc = footer.U32();
  if (footer_len != mcap::kFooterContent) {
    linear_scan_reason_ = "malformed footer record";
    return false;
  }
  if (summary_start == 0) {
    linear_scan_reason_ = "no summary section (written without an index)";
    return false;
  }
  if (summary_start < mcap::kMagicSize || summary_start > footer_pos ||
      (summary_offset_start != 0 && (summary_offset_start < summary_start || summary_offset_start > footer_pos))) {
    linear_scan_reason_ = "footer points outside the file";
    return false;
  }
  // The CRC covers the summary and summary offset sections and the footer up
  // to and including summary_offset_start.
  if (summary_crc != 0) {
    const uint64_t crc_end = footer_pos + mcap::kRecordPrefix + 16;
    const uint32_t crc = Crc32(map_ + summary_start, crc_end - summary_start);
    if (crc != summary_crc) {
      linear_scan_reason_ = "summary CRC mismatch (stored " + Hex32(summary_crc) + ", computed " + Hex32(crc) + ")";
      return false;
    }
  }
  try {
    std::vector<uint64_t> chunk_index_pos;
    ReadSummaryRecords(summary_start, summary_offset_start ? summary_offset_start : footer_pos, &chunk_index_pos);
    if (chunk_index_pos.empty()) {
      linear_scan_reason_ = "the summary has no chunk index";
      return false;
    }
    for (uint64_t pos : chunk_index_pos) {
      Cursor c(map_ + pos + mcap::kRecordPrefix, size_ - pos - mcap::kRecordPrefix);
      c.U64();  // message_start_time
      c.U64();  // message_end_time
      const uint64_t chunk_start = c.U64();
      const uint64_t chunk_length = c.U64();
      const uint32_t map_bytes = c.U32();
      Cursor offsets(c.Take(map_bytes), map_bytes);
      const uint64_t index_length = c.U64();
      if (chunk_start < mcap::kMagicSize || chunk_length < mcap::kRecordPrefix || chunk_start > summary_start ||
          chunk_length > summary_start - chunk_start || map_[chunk_start] != mcap::kChunk) {
        Fail(pos, "chunk index points at no chunk (byte " + std::to_string(chunk_start) + ")");
      }
      McapChunk chunk;
      ParseChunkRecord(chunk_start, chunk_length - mcap::kRecordPrefix, &chunk);
      const uint32_t index = uint32_t(chunks_.size());
      chunks_.push_back(chunk);
      if (offsets.Remaining() == 0 || index_length == 0) {
        // No message index for this chunk: read its records instead.
        const uint8_t* records = ChunkRecords(index);
        ScanRecords(records, records + chunk.uncompressed_size, index, 0);
        continue;
      }
      while (offsets.Remaining() > 0) {
        offsets.U16();  // channel id; the record repeats it
        const uint64_t at = offsets.U64();
        if (at > summary_start || map_[at] != mcap::kMessageIndex) {
          Fail(pos, "chunk index points at no message index (byte " + std::to_string(at) + ")");
        }
        Cursor head(map_ + at + 1, size_ - at - 1);
        const uint64_t len = head.U64();
        Cursor mi(head.Take(len), len);
        const uint16_t channel = mi.U16();
        const uint32_t entry_bytes = mi.U32();
        Cursor entries(mi.Take(entry_bytes), entry_bytes);
        while (entries.Remaining() > 0) {
          McapMessageRef ref;
          ref.log_time_ns = entries.U64();
          ref.offset = entries.U64();
          ref.chunk = index;
          ref.channel_id = channel;
          messages_.push_back(ref);
        }
      }
    }
  } catch (const Error& e) {
    linear_scan_reason_ = std::string("summary unreadable: ") + e.what();
  }
  for (const auto& m : messages_) {
    if (linear_scan_reason_.empty() && !FindChannel(m.channel_id)) {
      linear_scan_reason_ = "the summary lacks channel " + std::to_string(m.channel_id);
    }
  }
  if (!linear_scan_reason_.empty()) {
    schemas_.clear();
    channels_.clear();
    chunks_.clear();
    messages_.clear();
    StopPrefetch();
    cache_.clear();
    crc_checked_.clear();
    return false;
  }
  readable_bytes_ = size_;
  return true;
}

// Walks the file's records from the start; chunks are decompressed (and
// their CRC checked) to find their messages. Stops at the first record cut off.
void McapReader::LinearScan() {
  uint64_t pos = mcap::kMagicSize;
  bool complete = false;
  while (!complete) {
    if (size_ - pos < mcap::kRecordPrefix) break;
    Cursor head(map_ + pos, mcap::kRecordPrefix);
    const uint8_t op = head.U8();
    const uint64_t len = head.U64();
    if (len > size_ - pos - mcap::kRecordPrefix) break;
    Cursor content(map_ + pos + mcap::kRecordPrefix, len);
    try {
      switch (op) {
        case mcap::kHeader:
          profile_ = content.String();
          break;
        case mcap::kSchema:
          AddSchema(ParseSchema(content));
          break;
        case mcap::kChannel:
          AddChannel(ParseChannel(content));
          break;
        case mcap::kMessage:
          if (len < mcap::kMessageFixed) Fail(pos, "message record shorter than its fixed fields");
          {
            McapMessageRef ref;
            ref.channel_id = content.U16();
            content.U32();
            ref.log_time_ns = content.U64();
            ref.offset = pos;
            ref.chunk = kNoChunk;
            messages_.push_back(ref);
          }
          break;
        case mcap::kChunk: {
          McapChunk chunk;
          ParseChunkRecord(pos, len, &chunk);
          const uint32_t index = uint32_t(chunks_.size());
          chunks_.push_back(chunk);
          const uint8_t* records = ChunkRecords(index);
          ScanRecords(records, records + chunk.uncompressed_size, index, 0);
          break;
        }
        case mcap::kDataEnd:
        case mcap::kFooter:
          complete = true;
          break;
        default:
          break;  // indexes, attachments, metadata: not needed to read messages
      }
    } catch (const Error& e) {
      const std::string what = e.what();
      if (what.rfind(path_, 0) == 0) throw;
      Fail(pos, what);
    }
    pos += mcap::kRecordPrefix + len;
  }
  // A channel record comes before the messages on it: a message on a channel
  // none declares is damaged, and cannot be read as any type (the ROS 2
  // reader took a topic for it that was not there: rosbag_reader_fuzz).
  for (const McapMessageRef& m : messages_) {
    if (!FindChannel(m.channel_id)) {
      Fail(m.chunk == kNoChunk ? m.offset : chunks_[m.chunk].record_pos,
           "message on channel " + std::to_string(m.channel_id) + ", which no channel record declares");
    }
  }
  readable_bytes_ = pos;
  truncated_ = !complete;
}

void McapReader::ScanRecords(const uint8_t* begin, const uint8_t* end, uint32_t chunk, uint64_t base) {
  const uint8_t* p = begin;
  while (p < end) {
    const uint64_t at = uint64_t(p - begin);
    if (uint64_t(end - p) < mcap::kRecordPrefix) Fail(chunks_[chunk].record_pos, "chunk records cut short");
    Cursor head(p, mcap::kRecordPrefix);
    const uint8_t op = head.U8();
    const uint64_t len = head.U64();
    if (len > uint64_t(end - p) - mcap::kRecordPrefix) {
      Fail(chunks_[chunk].record_pos, "a record inside the chunk runs past its end");
    }
    Cursor content(p + mcap::kRecordPrefix, len);
    if (op == mcap::kSchema) AddSchema(ParseSchema(content));
    if (op == mcap::kChannel) AddChannel(ParseChannel(content));
    if (op == mcap::kMessage) {
      if (len < mcap::kMessageFixed) Fail(chunks_[chunk].record_pos, "message record shorter than its fixed fields");
      McapMessageRef ref;
      ref.channel_id = content.U16();
      content.U32();
      ref.log_time_ns = content.U64();
      ref.offset = base + at;
      ref.chunk = chunk;
      messages_.push_back(ref);
    }
    p += mcap::kRecordPrefix + len;
  }
}

// Decompresses one chunk into `out` and checks its CRC. Reads only the
// mapping and the path, so it also runs on the prefetch thread.
void McapReader::DecodeChunk(const McapChunk& c, Decompressor& decompressor, std::vector<uint8_t>* out) const {
  const std::string where = "chunk at byte " + std::to_string(c.record_pos);
  if (c.uncompressed_size > MaxDecompressedSize(c.compression, c.compressed_size)) {
    throw Error(path_ + ": " + where + ": declares " + std::to_string(c.uncompressed_size) + " bytes from " +
                std::to_string(c.compressed_size) + " compressed, more than " + c.compression + " can expand to");
  }
  out->resize(c.uncompressed_size);
  try {
    decompressor.Decompress(c.compression, map_ + c.records_pos, c.compressed_size, out->data(), out->size());
  } catch (const Error& e) {
    throw Error(path_ + ": " + where + ": " + e.what());
  }
  CheckCrc(c, out->data());
}

void McapReader::CheckCrc(const McapChunk& c, const uint8_t* records) const {
  if (c.uncompressed_crc == 0) return;  // not stored
  const uint32_t crc = Crc32(records, c.uncompressed_size);
  if (crc != c.uncompressed_crc) {
    throw Error(path_ + ": chunk at byte " + std::to_string(c.record_pos) + ": CRC mismatch (stored " +
                Hex32(c.uncompressed_crc) + ", computed " + Hex32(crc) + "): the chunk is corrupt");
  }
}

// Chunks are read in file order, so while the caller works through one, the
// next ones are decompressed on other threads (one per core, up to
// kPrefetchDepth): decompression overlaps the message decoding and itself.
void McapReader::StartPrefetch(uint32_t next) {
  if (next >= chunks_.size()) return;
  const McapChunk& c = chunks_[next];
  if (c.compression.empty() || !IsKnownMcapCompression(c.compression)) return;
  for (const auto& cached : cache_) {
    if (cached.chunk == next) return;
  }
  for (const auto& p : prefetch_) {
    if (p.chunk == next) return;
  }
  Prefetch p;
  p.chunk = next;
  if (idle_decompressors_.empty()) {
    p.decompressor = std::make_unique<Decompressor>();
  } else {
    p.decompressor = std::move(idle_decompressors_.back());
    idle_decompressors_.pop_back();
  }
  std::vector<uint8_t> buffer;
  if (!spare_.empty()) {
    buffer = std::move(spare_.back());
    spare_.pop_back();
  }
  Decompressor* d = p.decompressor.get();
  p.bytes = std::async(std::launch::async, [this, c, d, buffer = std::move(buffer)]() mutable {
    DecodeChunk(c, *d, &buffer);
    return std::move(buffer);
  });
  prefetch_.push_back(std::move(p));
}

// Waits for the oldest prefetch; true with its bytes in `out`, or rethrows its
// Error when `keep_error`, else drops it.
bool McapReader::FinishPrefetch(std::vector<uint8_t>* out, bool keep_error) {
  Prefetch p = std::move(prefetch_.front());
  prefetch_.pop_front();
  idle_decompressors_.push_back(std::move(p.decompressor));
  try {
    *out = p.bytes.get();
    return true;
  } catch (const Error&) {
    if (keep_error) throw;
    return false;  // a guess that was not needed: its error is met again if the chunk is read
  }
}

void McapReader::StopPrefetch() {
  while (!prefetch_.empty()) {
    std::vector<uint8_t> bytes;
    if (FinishPrefetch(&bytes, false) && spare_.size() < kPrefetchDepth) spare_.push_back(std::move(bytes));
  }
}

// The uncompressed records of `chunk`: in place for an uncompressed chunk,
// else from the cache, the prefetch, or decompressed now. The CRC is checked once.
const uint8_t* McapReader::ChunkRecords(uint32_t chunk) {
  const McapChunk& c = chunks_[chunk];
  if (crc_checked_.size() < chunks_.size()) crc_checked_.resize(chunks_.size(), false);
  const std::string where = "chunk at byte " + std::to_string(c.record_pos);
  if (!IsKnownMcapCompression(c.compression)) {
    throw Error(path_ + ": " + where + ": unknown compression \"" + c.compression +
                "\" (MCAP defines none, zstd and lz4)");
  }
  if (c.compression.empty()) {
    if (c.compressed_size != c.uncompressed_size) {
      throw Error(path_ + ": " + where + ": uncompressed chunk of " + std::to_string(c.compressed_size) +
                  " bytes declares " + std::to_string(c.uncompressed_size));
    }
    const uint8_t* records = map_ + c.records_pos;
    if (!crc_checked_[chunk]) CheckCrc(c, records);
    crc_checked_[chunk] = true;
    return records;
  }
  for (auto it = cache_.begin(); it != cache_.end(); ++it) {
    if (it->chunk == chunk) {
      cache_.splice(cache_.begin(), cache_, it);
      return cache_.front().bytes.data();
    }
  }
  // The oldest slot is reused; its buffer goes to the next prefetch.
  if (cache_.size() >= kCachedChunks) {
    cache_.splice(cache_.begin(), cache_, std::prev(cache_.end()));
  } else {
    cache_.emplace_front();
  }
  Cached& slot = cache_.front();
  slot.chunk = kNoChunk;
  bool prefetched = false;
  for (const auto& p : prefetch_) prefetched = prefetched || p.chunk == chunk;
  if (prefetched) {
    std::vector<uint8_t> bytes;
    while (prefetch_.front().chunk != chunk) FinishPrefetch(&bytes, false);  // skipped over
    FinishPrefetch(&bytes, true);  // rethrows the prefetch's Error
    std::swap(slot.bytes, bytes);
    if (spare_.size() < kPrefetchDepth) spare_.push_back(std::move(bytes));
  } else {
    StopPrefetch();
    DecodeChunk(c, decompressor_, &slot.bytes);
  }
  slot.chunk = chunk;
  crc_checked_[chunk] = true;
  for (uint32_t next = chunk + 1; prefetch_.size() < prefetch_depth_ && next <= chunk + kPrefetchDepth; ++next) {
    StartPrefetch(next);
  }
  return slot.bytes.data();
}

McapReader::Message McapReader::Read(const McapMessageRef& ref) {
  const uint8_t* base = map_;
  uint64_t limit = size_;
  if (ref.chunk != kNoChunk) {
    base = ChunkRecords(ref.chunk);
    limit = chunks_[ref.chunk].uncompressed_size;
  }
  const uint64_t where = ref.chunk == kNoChunk ? ref.offset : chunks_[ref.chunk].record_pos;
  if (ref.offset > limit || limit - ref.offset < mcap::kRecordPrefix + mcap::kMessageFixed ||
      base[ref.offset] != mcap::kMessage) {
    Fail(where, "the index points at no message record (offset " + std::to_string(ref.offset) + ")");
  }
  Cursor head(base + ref.offset + 1, 8);
  const uint64_t len = head.U64();
  if (len < mcap::kMessageFixed || len > limit - ref.offset - mcap::kRecordPrefix) {
    Fail(where, "message record runs past its chunk");
  }
  Cursor c(base + ref.offset + mcap::kRecordPrefix, len);
  Message m;
  c.U16();
  m.sequence = c.U32();
  m.log_time_ns = c.U64();
  m.publish_time_ns = c.U64();
  m.size = len - mcap::kMessageFixed;
  m.data = c.Take(m.size);
  return m;
}

void McapReader::Sort() {
  auto container = [this](const McapMessageRef& r) {
    return r.chunk == kNoChunk ? r.offset : chunks_[r.chunk].record_pos;
  };
  std::sort(messages_.begin(), messages_.end(), [&](const McapMessageRef& a, const McapMessageRef& b) {
    if (a.log_time_ns != b.log_time_ns) return a.log_time_ns < b.log_time_ns;
    const uint64_t ca = container(a), cb = container(b);
    if (ca != cb) return ca < cb;
    return a.offset < b.offset;
  });
}

}  // namespace forestinv::io
