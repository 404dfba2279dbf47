#include "bridge/mcap/mcap_writer.hpp"

#include <array>
#include <cerrno>
#include <cstring>
#include <limits>

#include <zstd.h>

namespace tether::mcap {
namespace {

enum Opcode : std::uint8_t {
  kHeader = 0x01,
  kFooter = 0x02,
  kSchema = 0x03,
  kChannel = 0x04,
  kMessage = 0x05,
  kChunk = 0x06,
  kMessageIndex = 0x07,
  kChunkIndex = 0x08,
  kStatistics = 0x0B,
  kSummaryOffset = 0x0E,
  kDataEnd = 0x0F,
};

constexpr char kMagic[] = {'\x89', 'M', 'C', 'A', 'P', '0', '\r', '\n'};

// Little-endian primitives (the spec's), appended to a byte string.
void u8(std::string& out, std::uint8_t v) {
  out.push_back(static_cast<char>(v));
}
template <typename T>
void le(std::string& out, T v) {
  for (std::size_t i = 0; i < sizeof(T); ++i)
    out.push_back(static_cast<char>((v >> (8 * i)) & 0xff));
}
void u16(std::string& out, std::uint16_t v) {
  le(out, v);
}
void u32(std::string& out, std::uint32_t v) {
  le(out, v);
}
void u64(std::string& out, std::uint64_t v) {
  le(out, v);
}
void str(std::string& out, std::string_view s) {
  u32(out, static_cast<std::uint32_t>(s.size()));
  out.append(s);
}
/// Overwrites the u32/u64 at `at` (a length prefix written before its content was known).
template <typename T>
void patch(std::string& out, std::size_t at, T v) {
  for (std::size_t i = 0; i < sizeof(T); ++i)
    out[at + i] = static_cast<char>((v >> (8 * i)) & 0xff);
}

/// <opcode><u64 length><content>.
std::string record(Opcode op, const std::string& content) {
  std::string out;
  out.reserve(9 + content.size());
  u8(out, op);
  u64(out, content.size());
  out.append(content);
  return out;
}

std::array<std::uint32_t, 256> crcTable() {
  std::array<std::uint32_t, 256> table{};
  for (std::uint32_t i = 0; i < 256; ++i) {
    std::uint32_t c = i;
    for (int k = 0; k < 8; ++k) c = (c & 1) ? 0xEDB88320u ^ (c >> 1) : c >> 1;
    table[i] = c;
  }
  return table;
}

}  // namespace

std::uint32_t crc32(std::uint32_t crc, const void* data, std::size_t size) {
  static const std::array<std::uint32_t, 256> table = crcTable();
  const auto* p = static_cast<const unsigned char*>(data);
  crc = ~crc;
  for (std::size_t i = 0; i < size; ++i) crc = table[(crc ^ p[i]) & 0xff] ^ (crc >> 8);
  return ~crc;
}

McapWriter::McapWriter(const std::string& path, McapOptions options)
    : path_(path), options_(std::move(options)) {
  file_ = std::fopen(path.c_str(), "wb");
  if (file_ == nullptr) {
    throw McapError("mcap: cannot create " + path + ": " + std::strerror(errno));
  }
  std::string head(kMagic, sizeof(kMagic));
  std::string header;
  str(header, options_.profile);
  str(header, options_.library);
  head += record(kHeader, header);
  writeFile(head, true);
}

McapWriter::~McapWriter() {
  try {
    close();
  } catch (const McapError&) {
    // a destructor cannot report it; close() explicitly to see it
  }
}

void McapWriter::writeFile(const std::string& bytes, bool data_section) {
  if (bytes.empty()) return;
  if (std::fwrite(bytes.data(), 1, bytes.size(), file_) != bytes.size()) {
    throw McapError("mcap: cannot write " + path_ + ": " + std::strerror(errno));
  }
  if (data_section) data_crc_ = crc32(data_crc_, bytes.data(), bytes.size());
  position_ += bytes.size();
  stats_.bytes = position_;
}

std::string McapWriter::schemaRecord(const Schema& s) const {
  std::string c;
  u16(c, s.id);
  str(c, s.name);
  str(c, s.encoding);
  str(c, s.data);
  return record(kSchema, c);
}

std::string McapWriter::channelRecord(const Channel& ch) const {
  std::string c;
  u16(c, ch.id);
  u16(c, ch.schema_id);
  str(c, ch.topic);
  str(c, ch.message_encoding);
  std::string map;
  for (const auto& [key, value] : ch.metadata) {
    str(map, key);
    str(map, value);
  }
  str(c, map);
  return record(kChannel, c);
}

std::uint16_t McapWriter::addSchema(std::string_view name, std::string_view encoding,
                                    std::string_view data) {
  if (file_ == nullptr) throw McapError("mcap: " + path_ + " is closed");
  if (schemas_.size() >= std::numeric_limits<std::uint16_t>::max() - 1) {
    throw McapError("mcap: " + path_ + ": too many schemas");
  }
  Schema s{static_cast<std::uint16_t>(schemas_.size() + 1), std::string(name),
           std::string(encoding), std::string(data)};
  writeFile(schemaRecord(s), true);
  schemas_.push_back(std::move(s));
  return schemas_.back().id;
}

std::uint16_t McapWriter::addChannel(std::uint16_t schema_id, std::string_view topic,
                                     std::string_view message_encoding,
                                     const std::map<std::string, std::string>& metadata) {
  if (file_ == nullptr) throw McapError("mcap: " + path_ + " is closed");
  if (schema_id > schemas_.size()) {
    throw McapError("mcap: " + path_ + ": channel " + std::string(topic) + " has unknown schema " +
                    std::to_string(schema_id));
  }
  if (channels_.size() >= std::numeric_limits<std::uint16_t>::max()) {
    throw McapError("mcap: " + path_ + ": too many channels");
  }
  Channel ch{static_cast<std::uint16_t>(channels_.size()), schema_id, std::string(topic),
             std::string(message_encoding), metadata};
  writeFile(channelRecord(ch), true);
  channels_.push_back(std::move(ch));
  channel_counts_.push_back(0);
  return channels_.back().id;
}

void McapWriter::write(std::uint16_t channel_id, std::uint64_t log_time, std::uint64_t publish_time,
                       std::string_view data) {
  if (file_ == nullptr) throw McapError("mcap: " + path_ + " is closed");
  if (channel_id >= channels_.size()) {
    throw McapError("mcap: " + path_ + ": message on unknown channel " +
                    std::to_string(channel_id));
  }
  if (chunk_records_.empty()) {
    chunk_start_ = log_time;
    chunk_end_ = log_time;
  }
  chunk_start_ = std::min(chunk_start_, log_time);
  chunk_end_ = std::max(chunk_end_, log_time);
  if (stats_.messages == 0) start_time_ = end_time_ = log_time;
  start_time_ = std::min(start_time_, log_time);
  end_time_ = std::max(end_time_, log_time);

  chunk_index_[channel_id].push_back({log_time, chunk_records_.size()});
  u8(chunk_records_, kMessage);
  u64(chunk_records_, 2 + 4 + 8 + 8 + data.size());
  u16(chunk_records_, channel_id);
  u32(chunk_records_, static_cast<std::uint32_t>(channel_counts_[channel_id]));
  u64(chunk_records_, log_time);
  u64(chunk_records_, publish_time);
  chunk_records_.append(data);
  ++channel_counts_[channel_id];
  ++stats_.messages;
  if (chunk_records_.size() >= options_.chunk_size) flushChunk();
}

void McapWriter::flushChunk() {
  if (chunk_records_.empty()) return;
  ChunkIndex index{};
  index.start_time = chunk_start_;
  index.end_time = chunk_end_;
  index.chunk_offset = position_;
  index.records_size = chunk_records_.size();

  const std::string* records = &chunk_records_;
  index.compression = "";
  if (options_.compression == McapCompression::kZstd) {
    compressed_.resize(ZSTD_compressBound(chunk_records_.size()));
    const std::size_t n =
        ZSTD_compress(compressed_.data(), compressed_.size(), chunk_records_.data(),
                      chunk_records_.size(), options_.zstd_level);
    if (ZSTD_isError(n)) {
      throw McapError("mcap: " + path_ + ": zstd: " + ZSTD_getErrorName(n));
    }
    compressed_.resize(n);
    records = &compressed_;
    index.compression = "zstd";
  }
  index.compressed_size = records->size();
  std::string c;
  u64(c, chunk_start_);
  u64(c, chunk_end_);
  u64(c, chunk_records_.size());  // uncompressed size
  u32(c, crc32(0, chunk_records_.data(), chunk_records_.size()));
  str(c, index.compression);
  u64(c, records->size());
  c.append(*records);
  stats_.uncompressed_bytes += chunk_records_.size();
  const std::string chunk = record(kChunk, c);
  index.chunk_length = chunk.size();
  writeFile(chunk, true);

  std::string indexes;
  for (const auto& [channel, entries] : chunk_index_) {
    index.index_offsets[channel] = position_ + indexes.size();
    std::string m;
    u16(m, channel);
    u32(m, static_cast<std::uint32_t>(entries.size() * 16));
    for (const IndexEntry& e : entries) {
      u64(m, e.log_time);
      u64(m, e.offset);
    }
    indexes += record(kMessageIndex, m);
  }
  index.index_length = indexes.size();
  writeFile(indexes, true);

  chunk_indexes_.push_back(std::move(index));
  chunk_records_.clear();
  chunk_index_.clear();
  ++stats_.chunks;
}

void McapWriter::close() {
  if (file_ == nullptr) return;
  flushChunk();
  {
    std::string c;
    u32(c, data_crc_);
    writeFile(record(kDataEnd, c), false);
  }
  const std::uint64_t summary_start = position_;
  std::string summary;
  std::string offsets;
  auto group = [&](Opcode op, const std::string& records) {
    if (records.empty()) return;
    std::string o;
    u8(o, op);
    u64(o, summary_start + summary.size());
    u64(o, records.size());
    offsets += record(kSummaryOffset, o);
    summary += records;
  };
  std::string schemas, channels, chunk_indexes;
  for (const Schema& s : schemas_) schemas += schemaRecord(s);
  for (const Channel& ch : channels_) channels += channelRecord(ch);
  for (const ChunkIndex& ci : chunk_indexes_) {
    std::string c;
    u64(c, ci.start_time);
    u64(c, ci.end_time);
    u64(c, ci.chunk_offset);
    u64(c, ci.chunk_length);
    std::string map;
    for (const auto& [channel, offset] : ci.index_offsets) {
      u16(map, channel);
      u64(map, offset);
    }
    str(c, map);
    u64(c, ci.index_length);
    str(c, ci.compression);
    u64(c, ci.compressed_size);
    u64(c, ci.records_size);
    chunk_indexes += record(kChunkIndex, c);
  }
  std::string statistics;
  {
    std::string c;
    u64(c, stats_.messages);
    u16(c, static_cast<std::uint16_t>(schemas_.size()));
    u32(c, static_cast<std::uint32_t>(channels_.size()));
    u32(c, 0);  // attachments
    u32(c, 0);  // metadata
    u32(c, static_cast<std::uint32_t>(chunk_indexes_.size()));
    u64(c, start_time_);
    u64(c, end_time_);
    std::string map;
    for (std::size_t i = 0; i < channels_.size(); ++i) {
      u16(map, static_cast<std::uint16_t>(i));
      u64(map, channel_counts_[i]);
    }
    str(c, map);
    statistics = record(kStatistics, c);
  }
  group(kSchema, schemas);
  group(kChannel, channels);
  group(kStatistics, statistics);
  group(kChunkIndex, chunk_indexes);

  const std::uint64_t summary_offset_start = summary_start + summary.size();
  std::string tail = summary + offsets;
  // The footer: its CRC covers the summary, the summary offsets and the footer up to the CRC.
  u8(tail, kFooter);
  u64(tail, 8 + 8 + 4);
  u64(tail, summary_start);
  u64(tail, summary_offset_start);
  u32(tail, crc32(0, tail.data(), tail.size()));
  tail.append(kMagic, sizeof(kMagic));
  writeFile(tail, false);
  const bool flushed = std::fflush(file_) == 0;
  const bool closed = std::fclose(file_) == 0;
  file_ = nullptr;
  if (!flushed || !closed)
    throw McapError("mcap: cannot write " + path_ + ": " + std::strerror(errno));
}

}  // namespace tether::mcap
