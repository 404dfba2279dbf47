#pragma once
// An MCAP writer (https://mcap.dev/spec, major version 0): schemas and channels in the data
// section, messages in chunks (zstd-compressed or not) each followed by its message indexes, and a
// summary (schemas, channels, statistics, chunk indexes) with its summary offsets, so readers can
// seek.

#include <cstdint>
#include <cstdio>
#include <map>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace tether::mcap {

/// A file that cannot be opened or written; the message names it.
class McapError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

enum class McapCompression { kNone, kZstd };

struct McapOptions {
  std::size_t chunk_size = 1 << 20;  // a chunk is closed once its records exceed this [bytes]
  McapCompression compression = McapCompression::kNone;
  int zstd_level = 3;
  std::string profile;  // Header.profile ("" : none)
  std::string library = "tether";
};

/// Counts of what was written so far.
struct McapStats {
  std::uint64_t messages = 0;
  std::uint64_t chunks = 0;
  std::uint64_t bytes = 0;               // written to the file (the open chunk not included)
  std::uint64_t uncompressed_bytes = 0;  // of the chunks' records written
};

/// CRC-32 (ISO-HDLC, zlib's) of data, continuing from crc (0 to start).
std::uint32_t crc32(std::uint32_t crc, const void* data, std::size_t size);

/// Writes one MCAP file. Not thread-safe: one writer thread. close() (or the destructor) writes the
/// last chunk, the summary and the footer; a file that was not closed has no summary.
class McapWriter {
 public:
  /// Creates (truncates) path and writes the magic and the header. Throws McapError naming path.
  explicit McapWriter(const std::string& path, McapOptions options = {});
  ~McapWriter();
  McapWriter(const McapWriter&) = delete;
  McapWriter& operator=(const McapWriter&) = delete;

  /// A schema (encoding "jsonschema", "protobuf", ...); returns its id (1, 2, ...).
  std::uint16_t addSchema(std::string_view name, std::string_view encoding, std::string_view data);
  /// A channel of schema_id (0: schemaless); returns its id (0, 1, ...).
  std::uint16_t addChannel(std::uint16_t schema_id, std::string_view topic,
                           std::string_view message_encoding,
                           const std::map<std::string, std::string>& metadata = {});
  /// One message; log_time and publish_time in ns (of the epoch, by convention). The sequence
  /// number is the channel's count so far. Throws McapError for an unknown channel.
  void write(std::uint16_t channel_id, std::uint64_t log_time, std::uint64_t publish_time,
             std::string_view data);
  void close();

  const McapStats& stats() const { return stats_; }
  const std::string& path() const { return path_; }

 private:
  struct Schema {
    std::uint16_t id;
    std::string name, encoding, data;
  };
  struct Channel {
    std::uint16_t id, schema_id;
    std::string topic, message_encoding;
    std::map<std::string, std::string> metadata;
  };
  struct IndexEntry {
    std::uint64_t log_time, offset;
  };
  struct ChunkIndex {
    std::uint64_t start_time, end_time, chunk_offset, chunk_length, index_length, records_size,
        compressed_size;
    std::string compression;
    std::map<std::uint16_t, std::uint64_t> index_offsets;
  };

  void flushChunk();
  void writeFile(const std::string& bytes, bool data_section);
  std::string schemaRecord(const Schema& s) const;
  std::string channelRecord(const Channel& c) const;

  std::string path_;
  McapOptions options_;
  std::FILE* file_ = nullptr;
  std::uint64_t position_ = 0;
  std::uint32_t data_crc_ = 0;
  std::vector<Schema> schemas_;
  std::vector<Channel> channels_;
  std::vector<std::uint64_t> channel_counts_;  // per channel id
  std::vector<ChunkIndex> chunk_indexes_;
  std::uint64_t start_time_ = 0, end_time_ = 0;
  // the open chunk
  std::string chunk_records_;
  std::string compressed_;
  std::map<std::uint16_t, std::vector<IndexEntry>> chunk_index_;
  std::uint64_t chunk_start_ = 0, chunk_end_ = 0;
  McapStats stats_;
};

}  // namespace tether::mcap
