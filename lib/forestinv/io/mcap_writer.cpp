#include "forestinv/io/mcap_writer.hpp"

#include <algorithm>
#include <cstring>
#include <limits>

#include "forestinv/core/error.hpp"
#include "forestinv/io/mcap_compression.hpp"
#include "forestinv/io/mcap_crc32.hpp"
#include "forestinv/io/mcap_format.hpp"

namespace forestinv::io {
namespace {

// Appends MCAP's little-endian primitives.
struct Bytes {
  std::vector<uint8_t>* out;
  template <class T>
  void Fixed(T v) {
    const size_t n = out->size();
    out->resize(n + sizeof(T));
    std::memcpy(out->data() + n, &v, sizeof(T));
  }
  void U8(uint8_t v) { out->push_back(v); }
  void U16(uint16_t v) { Fixed(v); }
  void U32(uint32_t v) { Fixed(v); }
  void U64(uint64_t v) { Fixed(v); }
  void Raw(const void* p, size_t n) {
    const auto* b = static_cast<const uint8_t*>(p);
    out->insert(out->end(), b, b + n);
  }
  void Str(const std::string& s) {
    U32(uint32_t(s.size()));
    Raw(s.data(), s.size());
  }
};

// <opcode><content length><content>
void AppendRecord(std::vector<uint8_t>* out, uint8_t op, const std::vector<uint8_t>& content) {
  Bytes b{out};
  b.U8(op);
  b.U64(content.size());
  b.Raw(content.data(), content.size());
}

std::vector<uint8_t> SchemaContent(uint16_t id, const std::string& name, const std::string& encoding,
                                   const std::string& data) {
  std::vector<uint8_t> c;
  Bytes b{&c};
  b.U16(id);
  b.Str(name);
  b.Str(encoding);
  b.Str(data);
  return c;
}

std::vector<uint8_t> ChannelContent(uint16_t id, uint16_t schema_id, const std::string& topic,
                                    const std::string& encoding, const std::map<std::string, std::string>& meta) {
  std::vector<uint8_t> c, m;
  Bytes b{&c}, bm{&m};
  for (const auto& [k, v] : meta) {
    bm.Str(k);
    bm.Str(v);
  }
  b.U16(id);
  b.U16(schema_id);
  b.Str(topic);
  b.Str(encoding);
  b.U32(uint32_t(m.size()));
  b.Raw(m.data(), m.size());
  return c;
}

}  // namespace

McapWriter::McapWriter(const std::string& path, const McapWriterOptions& options)
    : path_(path), options_(options) {
  if (!IsKnownMcapCompression(options.compression)) {
    throw Error(path + ": unknown MCAP compression \"" + options.compression + "\" (choose none, zstd or lz4)");
  }
  out_.open(path, std::ios::binary | std::ios::trunc);
  if (!out_) throw Error(path + ": cannot create");
  std::vector<uint8_t> head(mcap::kMagic, mcap::kMagic + mcap::kMagicSize), header;
  Bytes b{&header};
  b.Str(options.profile);
  b.Str(options.library);
  AppendRecord(&head, mcap::kHeader, header);
  Emit(head);
}

McapWriter::~McapWriter() {
  try {
    Close();
  } catch (...) {
    // Lost: Close() reports it to callers who want to know.
  }
}

void McapWriter::Emit(const std::vector<uint8_t>& bytes) {
  out_.write(reinterpret_cast<const char*>(bytes.data()), std::streamsize(bytes.size()));
  if (!out_) throw Error(path_ + ": write failed at byte " + std::to_string(pos_));
  pos_ += bytes.size();
}

uint16_t McapWriter::AddSchema(const std::string& name, const std::string& encoding, const std::string& data) {
  if (schemas_.size() >= 0xfffe) throw Error(path_ + ": too many schemas");
  schemas_.push_back({name, encoding, data});
  schema_written_.push_back(false);
  return uint16_t(schemas_.size());
}

uint16_t McapWriter::AddChannel(uint16_t schema_id, const std::string& topic, const std::string& message_encoding,
                                const std::map<std::string, std::string>& metadata) {
  if (schema_id > schemas_.size()) throw Error(path_ + ": " + topic + ": no schema " + std::to_string(schema_id));
  if (channels_.size() >= 0xfffe) throw Error(path_ + ": too many channels");
  channels_.push_back({schema_id, topic, message_encoding, metadata});
  sequence_.push_back(0);
  return uint16_t(channels_.size() - 1);
}

void McapWriter::Write(uint16_t channel_id, uint64_t log_time_ns, uint64_t publish_time_ns, const uint8_t* data,
                       size_t size) {
  if (closed_) throw Error(path_ + ": write after Close()");
  if (channel_id >= channels_.size()) throw Error(path_ + ": no channel " + std::to_string(channel_id));
  Channel& ch = channels_[channel_id];
  if (!ch.written) {
    if (ch.schema_id != 0 && !schema_written_[ch.schema_id - 1]) {
      const Schema& s = schemas_[ch.schema_id - 1];
      AppendRecord(&chunk_, mcap::kSchema, SchemaContent(ch.schema_id, s.name, s.encoding, s.data));
      schema_written_[ch.schema_id - 1] = true;
    }
    AppendRecord(&chunk_, mcap::kChannel, ChannelContent(channel_id, ch.schema_id, ch.topic, ch.encoding, ch.metadata));
    ch.written = true;
  }
  if (chunk_index_.empty()) chunk_start_ns_ = chunk_end_ns_ = log_time_ns;
  chunk_start_ns_ = std::min(chunk_start_ns_, log_time_ns);
  chunk_end_ns_ = std::max(chunk_end_ns_, log_time_ns);
  chunk_index_[channel_id].emplace_back(log_time_ns, chunk_.size());
  Bytes b{&chunk_};
  b.U8(mcap::kMessage);
  b.U64(mcap::kMessageFixed + size);
  b.U16(channel_id);
  b.U32(sequence_[channel_id]++);
  b.U64(log_time_ns);
  b.U64(publish_time_ns);
  b.Raw(data, size);
  if (message_count_ == 0) start_ns_ = end_ns_ = log_time_ns;
  start_ns_ = std::min(start_ns_, log_time_ns);
  end_ns_ = std::max(end_ns_, log_time_ns);
  ++message_count_;
  ++channel_counts_[channel_id];
  // A message larger than a chunk gets a chunk of its own.
  if (chunk_.size() >= options_.chunk_size_bytes) FlushChunk();
}

void McapWriter::FlushChunk() {
  if (chunk_.empty()) return;
  const std::vector<uint8_t> compressed = Compress(options_.compression, chunk_.data(), chunk_.size());
  const uint32_t crc = options_.write_crcs ? Crc32(chunk_.data(), chunk_.size()) : 0;
  std::vector<uint8_t> record;
  Bytes b{&record};
  b.U8(mcap::kChunk);
  b.U64(8 + 8 + 8 + 4 + 4 + options_.compression.size() + 8 + compressed.size());
  b.U64(chunk_start_ns_);
  b.U64(chunk_end_ns_);
  b.U64(chunk_.size());
  b.U32(crc);
  b.Str(options_.compression);
  b.U64(compressed.size());
  b.Raw(compressed.data(), compressed.size());
  const uint64_t chunk_pos = pos_;
  const uint64_t chunk_length = record.size();
  // Message index records, one per channel, right after the chunk.
  std::map<uint16_t, uint64_t> index_offsets;
  uint64_t at = chunk_pos + chunk_length;
  for (const auto& [channel, entries] : chunk_index_) {
    std::vector<uint8_t> content;
    Bytes c{&content};
    c.U16(channel);
    c.U32(uint32_t(entries.size() * 16));
    for (const auto& [t, off] : entries) {
      c.U64(t);
      c.U64(off);
    }
    index_offsets[channel] = at;
    const size_t before = record.size();
    AppendRecord(&record, mcap::kMessageIndex, content);
    at += record.size() - before;
  }
  Emit(record);
  std::vector<uint8_t> ci;
  Bytes c{&ci};
  c.U64(chunk_start_ns_);
  c.U64(chunk_end_ns_);
  c.U64(chunk_pos);
  c.U64(chunk_length);
  c.U32(uint32_t(index_offsets.size() * 10));
  for (const auto& [channel, off] : index_offsets) {
    c.U16(channel);
    c.U64(off);
  }
  c.U64(record.size() - chunk_length);
  c.Str(options_.compression);
  c.U64(compressed.size());
  c.U64(chunk_.size());
  AppendRecord(&chunk_indexes_, mcap::kChunkIndex, ci);
  ++chunk_count_;
  chunk_.clear();
  chunk_index_.clear();
}

void McapWriter::Close() {
  if (closed_) return;
  closed_ = true;
  FlushChunk();
  std::vector<uint8_t> data_end;
  AppendRecord(&data_end, mcap::kDataEnd, {0, 0, 0, 0});  // data_section_crc 0: not computed
  Emit(data_end);
  uint64_t summary_start = 0, summary_offset_start = 0;
  std::vector<uint8_t> summary;
  if (options_.write_summary) {
    summary_start = pos_;
    struct Group {
      uint8_t op;
      uint64_t start, length;
    };
    std::vector<Group> groups;
    auto group = [&](uint8_t op, size_t before) {
      if (summary.size() > before) groups.push_back({op, summary_start + before, summary.size() - before});
    };
    size_t before = summary.size();
    for (size_t i = 0; i < schemas_.size(); ++i) {
      AppendRecord(&summary, mcap::kSchema,
                   SchemaContent(uint16_t(i + 1), schemas_[i].name, schemas_[i].encoding, schemas_[i].data));
    }
    group(mcap::kSchema, before);
    before = summary.size();
    for (size_t i = 0; i < channels_.size(); ++i) {
      const Channel& ch = channels_[i];
      AppendRecord(&summary, mcap::kChannel, ChannelContent(uint16_t(i), ch.schema_id, ch.topic, ch.encoding, ch.metadata));
    }
    group(mcap::kChannel, before);
    before = summary.size();
    std::vector<uint8_t> stats;
    Bytes s{&stats};
    s.U64(message_count_);
    s.U16(uint16_t(schemas_.size()));
    s.U32(uint32_t(channels_.size()));
    s.U32(0);  // attachments
    s.U32(0);  // metadata
    s.U32(chunk_count_);
    s.U64(start_ns_);
    s.U64(end_ns_);
    s.U32(uint32_t(channel_counts_.size() * 10));
    for (const auto& [channel, n] : channel_counts_) {
      s.U16(channel);
      s.U64(n);
    }
    AppendRecord(&summary, mcap::kStatistics, stats);
    group(mcap::kStatistics, before);
    before = summary.size();
    summary.insert(summary.end(), chunk_indexes_.begin(), chunk_indexes_.end());
    group(mcap::kChunkIndex, before);
    summary_offset_start = summary_start + summary.size();
    for (const Group& g : groups) {
      std::vector<uint8_t> so;
      Bytes o{&so};
      o.U8(g.op);
      o.U64(g.start);
      o.U64(g.length);
      AppendRecord(&summary, mcap::kSummaryOffset, so);
    }
  }
  Bytes f{&summary};
  f.U8(mcap::kFooter);
  f.U64(mcap::kFooterContent);
  f.U64(summary_start);
  f.U64(summary_offset_start);
  // The summary CRC runs from the summary's start through summary_offset_start.
  f.U32(options_.write_summary && options_.write_crcs ? Crc32(summary.data(), summary.size()) : 0);
  f.Raw(mcap::kMagic, mcap::kMagicSize);
  Emit(summary);
  out_.close();
  if (!out_) throw Error(path_ + ": cannot finish writing");
}

}  // namespace forestinv::io
