#pragma once
// MCAP (https://mcap.dev/spec, major version 0), the log format of Foxglove and ROS 2 bags, written
// and read from its specification (Debian packages no MCAP library). The writer makes chunked files
// (optionally zstd-compressed) with message indexes, chunk indexes, statistics, a metadata index and
// a summary offset section, so that indexed readers (Foxglove Studio, @mcap/core) seek by time. The
// reader reads any valid file front to back, checks every length against the file before it
// allocates, and every CRC it is given; a truncated or corrupted file is an Error naming the file
// and the byte offset.
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace stereonav::io::mcap {

using KeyValues = std::map<std::string, std::string>;

struct Schema {
  std::uint16_t id = 0;
  std::string name, encoding;  ///< e.g. "foxglove.CompressedImage", "jsonschema"
  std::string data;
};

struct Channel {
  std::uint16_t id = 0, schema_id = 0;
  std::string topic, message_encoding;  ///< e.g. "/camera/left", "json"
  KeyValues metadata;
};

struct Message {
  std::uint16_t channel_id = 0;
  std::uint32_t sequence = 0;
  std::uint64_t log_time_ns = 0, publish_time_ns = 0;
  std::string_view data;  ///< valid during the callback only
};

struct Metadata {
  std::string name;
  KeyValues values;
};

enum class Compression { kNone, kZstd };

struct WriterOptions {
  std::string profile;  ///< "" = none (our own JSON schemas)
  std::string library = "stereonav";
  Compression compression = Compression::kZstd;
  int zstd_level = 3;
  std::size_t chunk_size_bytes = 4u << 20;  ///< a chunk is closed once its records exceed this
};

/// Writes DIR/NAME.mcap.tmp and renames it over the target on close(): a crash or an exception
/// leaves no half-written log under the target's name.
class Writer {
 public:
  Writer(std::filesystem::path path, WriterOptions options = {});
  ~Writer();
  Writer(const Writer&) = delete;
  Writer& operator=(const Writer&) = delete;

  std::uint16_t addSchema(const std::string& name, const std::string& encoding, const std::string& data);
  std::uint16_t addChannel(std::uint16_t schema_id, const std::string& topic, const std::string& message_encoding,
                           const KeyValues& metadata = {});
  /// Messages are expected in non-decreasing log time (the chunk's time range is kept either way).
  void write(std::uint16_t channel_id, std::uint64_t log_time_ns, std::string_view data);
  void addMetadata(const std::string& name, const KeyValues& values);
  /// Writes the summary and the footer and renames the file into place.
  void close();
  std::uint64_t messageCount() const { return message_count_; }

 private:
  void put(std::string_view bytes);
  void flushChunk();

  std::filesystem::path path_, temp_;
  WriterOptions options_;
  std::ofstream out_;
  bool closed_ = false;
  std::uint64_t offset_ = 0;
  std::uint32_t data_crc_ = 0;
  std::vector<std::string> schema_records_, channel_records_, chunk_index_records_, metadata_index_records_;
  std::map<std::uint16_t, std::uint32_t> next_sequence_;
  std::map<std::uint16_t, std::uint64_t> channel_counts_;
  std::uint64_t message_count_ = 0, start_ns_ = UINT64_MAX, end_ns_ = 0;
  std::uint32_t chunk_count_ = 0, metadata_count_ = 0;
  // The open chunk: its records and, per channel, (log time, offset in the records).
  std::string chunk_;
  std::uint64_t chunk_start_ns_ = UINT64_MAX, chunk_end_ns_ = 0;
  std::map<std::uint16_t, std::vector<std::pair<std::uint64_t, std::uint64_t>>> chunk_index_;
};

struct Summary {
  std::string profile, library;
  std::map<std::uint16_t, Schema> schemas;
  std::map<std::uint16_t, Channel> channels;
  std::vector<Metadata> metadata;
  std::map<std::uint16_t, std::uint64_t> message_counts;  ///< per channel, as read
  std::uint64_t messages = 0, chunks = 0;
  std::uint64_t start_ns = 0, end_ns = 0;
  std::string compression;  ///< of the chunks ("" none, "zstd"; "mixed")
  std::uint64_t file_bytes = 0;
};

/// Reads a whole file front to back: `on_message` (may be empty) sees every message in file order
/// with its channel; the summary is what was read. Throws Error naming the file and what is wrong.
Summary read(const std::filesystem::path& path,
             const std::function<void(const Channel& channel, const Message& message)>& on_message = {});

}  // namespace stereonav::io::mcap
