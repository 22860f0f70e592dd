#include "stereonav/io/mcap.hpp"

#include <zlib.h>
#include <zstd.h>

#include <cstring>

#include <fmt/format.h>

#include "stereonav/core/error.hpp"

namespace stereonav::io::mcap {
namespace {

constexpr char kMagic[] = "\x89MCAP0\r\n";
constexpr std::size_t kMagicSize = 8;

enum Op : std::uint8_t {
  kHeader = 0x01,
  kFooter = 0x02,
  kSchema = 0x03,
  kChannel = 0x04,
  kMessage = 0x05,
  kChunk = 0x06,
  kMessageIndex = 0x07,
  kChunkIndex = 0x08,
  kAttachment = 0x09,
  kAttachmentIndex = 0x0A,
  kStatistics = 0x0B,
  kMetadata = 0x0C,
  kMetadataIndex = 0x0D,
  kSummaryOffset = 0x0E,
  kDataEnd = 0x0F,
};

/// A decompressed chunk or a record larger than this is refused before it is allocated.
constexpr std::uint64_t kMaxRecordBytes = 1ull << 30;

std::uint32_t crc(std::uint32_t running, std::string_view bytes) {
  return static_cast<std::uint32_t>(
      ::crc32(running, reinterpret_cast<const Bytef*>(bytes.data()), static_cast<uInt>(bytes.size())));
}

// Little-endian field encoding (the spec's serialization section).
struct Out {
  std::string b;
  Out& u8(std::uint8_t v) { return b.push_back(static_cast<char>(v)), *this; }
  template <typename T>
  Out& le(T v) {
    for (std::size_t i = 0; i < sizeof(T); ++i)
      b.push_back(static_cast<char>((static_cast<std::uint64_t>(v) >> (8 * i)) & 0xFF));
    return *this;
  }
  Out& str(std::string_view s) { return le<std::uint32_t>(static_cast<std::uint32_t>(s.size())), b.append(s), *this; }
  Out& map(const KeyValues& m) {
    Out body;
    for (const auto& [k, v] : m) body.str(k).str(v);
    return str(body.b);
  }
};

std::string record(Op op, const std::string& content) {
  Out r;
  r.u8(op).le<std::uint64_t>(content.size());
  r.b += content;
  return r.b;
}

class In {
 public:
  In(std::string_view b, const std::string& where) : b_(b), where_(where) {}
  template <typename T>
  T le() {
    need(sizeof(T));
    std::uint64_t v = 0;
    for (std::size_t i = 0; i < sizeof(T); ++i)
      v |= static_cast<std::uint64_t>(static_cast<unsigned char>(b_[pos_ + i])) << (8 * i);
    pos_ += sizeof(T);
    return static_cast<T>(v);
  }
  std::uint8_t u8() { return le<std::uint8_t>(); }
  std::string_view bytes(std::uint64_t n) {
    need(n);
    std::string_view s = b_.substr(pos_, n);
    pos_ += n;
    return s;
  }
  std::string str() { return std::string(bytes(le<std::uint32_t>())); }
  KeyValues map() {
    In body(bytes(le<std::uint32_t>()), where_);
    KeyValues m;
    while (!body.done()) {
      std::string k = body.str();
      m[k] = body.str();
    }
    return m;
  }
  std::string_view rest() { return bytes(b_.size() - pos_); }
  bool done() const { return pos_ >= b_.size(); }
  std::size_t pos() const { return pos_; }

 private:
  void need(std::uint64_t n) const {
    if (n > b_.size() - pos_) throw Error(fmt::format("{}: a record ends early (corrupted file)", where_));
  }
  std::string_view b_;
  std::size_t pos_ = 0;
  const std::string& where_;
};

}  // namespace

// ---- Writer ----

Writer::Writer(std::filesystem::path path, WriterOptions options)
    : path_(std::move(path)), options_(std::move(options)) {
  if (options_.chunk_size_bytes == 0) throw Error("MCAP writer: chunk_size_bytes must be > 0");
  temp_ = path_;
  temp_ += ".tmp";
  out_.open(temp_, std::ios::binary | std::ios::trunc);
  if (!out_)
    throw Error(fmt::format("{}: cannot create the log (is its directory there and writable?)", path_.string()));
  put(std::string_view(kMagic, kMagicSize));
  put(record(kHeader, Out().str(options_.profile).str(options_.library).b));
}

Writer::~Writer() {
  if (closed_) return;
  out_.close();
  std::error_code ignored;
  std::filesystem::remove(temp_, ignored);  // an unfinished log never takes the target's name
}

void Writer::put(std::string_view bytes) {
  out_.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  if (!out_) throw Error(fmt::format("{}: write failed (disk full?)", temp_.string()));
  data_crc_ = crc(data_crc_, bytes);
  offset_ += bytes.size();
}

std::uint16_t Writer::addSchema(const std::string& name, const std::string& encoding, const std::string& data) {
  const auto id = static_cast<std::uint16_t>(schema_records_.size() + 1);
  std::string r = record(kSchema, Out().le<std::uint16_t>(id).str(name).str(encoding).str(data).b);
  flushChunk();  // a schema precedes the chunks that use it
  put(r);
  schema_records_.push_back(std::move(r));
  return id;
}

std::uint16_t Writer::addChannel(std::uint16_t schema_id, const std::string& topic, const std::string& message_encoding,
                                 const KeyValues& metadata) {
  STEREONAV_CHECK(schema_id <= schema_records_.size(), "MCAP channel of an unknown schema");
  const auto id = static_cast<std::uint16_t>(channel_records_.size() + 1);
  std::string r =
      record(kChannel,
             Out().le<std::uint16_t>(id).le<std::uint16_t>(schema_id).str(topic).str(message_encoding).map(metadata).b);
  flushChunk();
  put(r);
  channel_records_.push_back(std::move(r));
  next_sequence_[id] = 0;
  channel_counts_[id] = 0;
  return id;
}

void Writer::write(std::uint16_t channel_id, std::uint64_t log_time_ns, std::string_view data) {
  STEREONAV_CHECK(channel_id >= 1 && channel_id <= channel_records_.size(), "MCAP message on an unknown channel");
  chunk_index_[channel_id].emplace_back(log_time_ns, chunk_.size());
  Out m;
  m.le<std::uint16_t>(channel_id)
      .le<std::uint32_t>(next_sequence_[channel_id]++)
      .le<std::uint64_t>(log_time_ns)
      .le<std::uint64_t>(log_time_ns);
  m.b.append(data);
  chunk_ += record(kMessage, m.b);
  chunk_start_ns_ = std::min(chunk_start_ns_, log_time_ns);
  chunk_end_ns_ = std::max(chunk_end_ns_, log_time_ns);
  start_ns_ = std::min(start_ns_, log_time_ns);
  end_ns_ = std::max(end_ns_, log_time_ns);
  ++message_count_;
  ++channel_counts_[channel_id];
  if (chunk_.size() >= options_.chunk_size_bytes) flushChunk();
}

void Writer::addMetadata(const std::string& name, const KeyValues& values) {
  flushChunk();
  const std::string r = record(kMetadata, Out().str(name).map(values).b);
  metadata_index_records_.push_back(
      record(kMetadataIndex, Out().le<std::uint64_t>(offset_).le<std::uint64_t>(r.size()).str(name).b));
  put(r);
  ++metadata_count_;
}

void Writer::flushChunk() {
  if (chunk_.empty()) return;
  std::string compressed;
  std::string compression;
  if (options_.compression == Compression::kZstd) {
    compressed.resize(ZSTD_compressBound(chunk_.size()));
    const std::size_t n =
        ZSTD_compress(compressed.data(), compressed.size(), chunk_.data(), chunk_.size(), options_.zstd_level);
    if (ZSTD_isError(n))
      throw Error(fmt::format("{}: zstd compression failed: {}", temp_.string(), ZSTD_getErrorName(n)));
    compressed.resize(n);
    compression = "zstd";
  } else {
    compressed = chunk_;
  }
  Out c;
  c.le<std::uint64_t>(chunk_start_ns_).le<std::uint64_t>(chunk_end_ns_).le<std::uint64_t>(chunk_.size());
  c.le<std::uint32_t>(crc(0, chunk_)).str(compression).le<std::uint64_t>(compressed.size());
  c.b += compressed;
  const std::uint64_t chunk_offset = offset_;
  const std::string chunk_record = record(kChunk, c.b);
  put(chunk_record);
  // Message indexes, one per channel in the chunk, right after it.
  const std::uint64_t index_start = offset_;
  Out offsets;
  for (const auto& [channel, entries] : chunk_index_) {
    Out e;
    for (const auto& [t, at] : entries) e.le<std::uint64_t>(t).le<std::uint64_t>(at);
    offsets.le<std::uint16_t>(channel).le<std::uint64_t>(offset_);
    put(record(kMessageIndex, Out().le<std::uint16_t>(channel).str(e.b).b));
  }
  Out ci;
  ci.le<std::uint64_t>(chunk_start_ns_).le<std::uint64_t>(chunk_end_ns_).le<std::uint64_t>(chunk_offset);
  ci.le<std::uint64_t>(chunk_record.size()).str(offsets.b).le<std::uint64_t>(offset_ - index_start);
  ci.str(compression).le<std::uint64_t>(compressed.size()).le<std::uint64_t>(chunk_.size());
  chunk_index_records_.push_back(record(kChunkIndex, ci.b));
  ++chunk_count_;
  chunk_.clear();
  chunk_index_.clear();
  chunk_start_ns_ = UINT64_MAX;
  chunk_end_ns_ = 0;
}

void Writer::close() {
  if (closed_) return;
  flushChunk();
  put(record(kDataEnd, Out().le<std::uint32_t>(data_crc_).b));
  const std::uint64_t summary_start = offset_;
  std::uint32_t summary_crc = 0;
  std::vector<std::tuple<Op, std::uint64_t, std::uint64_t>> groups;
  const auto group = [&](Op op, const std::vector<std::string>& records) {
    if (records.empty()) return;
    const std::uint64_t start = offset_;
    for (const std::string& r : records) put(r), summary_crc = crc(summary_crc, r);
    groups.emplace_back(op, start, offset_ - start);
  };
  group(kSchema, schema_records_);
  group(kChannel, channel_records_);
  Out st;
  st.le<std::uint64_t>(message_count_)
      .le<std::uint16_t>(schema_records_.size())
      .le<std::uint32_t>(channel_records_.size());
  st.le<std::uint32_t>(0).le<std::uint32_t>(metadata_count_).le<std::uint32_t>(chunk_count_);
  st.le<std::uint64_t>(message_count_ ? start_ns_ : 0).le<std::uint64_t>(end_ns_);
  Out counts;
  for (const auto& [id, n] : channel_counts_) counts.le<std::uint16_t>(id).le<std::uint64_t>(n);
  st.str(counts.b);
  group(kStatistics, {record(kStatistics, st.b)});
  group(kChunkIndex, chunk_index_records_);
  group(kMetadataIndex, metadata_index_records_);
  const std::uint64_t summary_offset_start = offset_;
  for (const auto& [op, start, length] : groups) {
    const std::string r = record(kSummaryOffset, Out().u8(op).le<std::uint64_t>(start).le<std::uint64_t>(length).b);
    put(r);
    summary_crc = crc(summary_crc, r);
  }
  // The footer's CRC covers the summary, the summary offsets and the footer up to this field.
  Out footer_head;
  footer_head.u8(kFooter)
      .le<std::uint64_t>(8 + 8 + 4)
      .le<std::uint64_t>(summary_start)
      .le<std::uint64_t>(summary_offset_start);
  summary_crc = crc(summary_crc, footer_head.b);
  put(footer_head.b);
  put(Out().le<std::uint32_t>(summary_crc).b);
  put(std::string_view(kMagic, kMagicSize));
  out_.close();
  if (!out_) throw Error(fmt::format("{}: write failed (disk full?)", temp_.string()));
  std::error_code ec;
  std::filesystem::rename(temp_, path_, ec);
  if (ec) throw Error(fmt::format("{}: cannot move the finished log into place: {}", path_.string(), ec.message()));
  closed_ = true;
}

// ---- Reader ----

namespace {

std::string decompress(std::string_view compressed, const std::string& compression, std::uint64_t size,
                       const std::string& where) {
  if (compression.empty()) {
    if (compressed.size() != size) throw Error(fmt::format("{}: an uncompressed chunk's size does not match", where));
    return std::string(compressed);
  }
  if (compression != "zstd") {
    throw Error(fmt::format("{}: chunk compression '{}' is not supported (zstd or none; `mcap convert` re-encodes)",
                            where, compression));
  }
  if (size > kMaxRecordBytes)
    throw Error(fmt::format("{}: a chunk claims {} bytes uncompressed (over 1 GiB)", where, size));
  std::string out(size, '\0');
  const std::size_t n = ZSTD_decompress(out.data(), out.size(), compressed.data(), compressed.size());
  if (ZSTD_isError(n) || n != size)
    throw Error(fmt::format("{}: a zstd chunk does not decompress (corrupted file)", where));
  return out;
}

class FileReader {
 public:
  FileReader(const std::filesystem::path& path, Summary& summary,
             const std::function<void(const Channel&, const Message&)>& on_message)
      : path_(path), s_(summary), on_message_(on_message) {}

  void run() {
    std::ifstream in(path_, std::ios::binary);
    if (!in) throw Error(fmt::format("{}: cannot open the log (does it exist?)", path_.string()));
    in.seekg(0, std::ios::end);
    const auto size = static_cast<std::uint64_t>(in.tellg());
    in.seekg(0);
    s_.file_bytes = size;
    char magic[kMagicSize];
    if (size < kMagicSize || !in.read(magic, kMagicSize) || std::memcmp(magic, kMagic, kMagicSize) != 0) {
      throw Error(fmt::format("{}: not an MCAP file (its first bytes are not the MCAP magic)", path_.string()));
    }
    std::uint64_t at = kMagicSize;
    std::uint32_t data_crc = crc(0, std::string_view(kMagic, kMagicSize));
    bool data_ended = false, footer = false;
    std::string content;
    while (!footer) {
      if (size - at < 9) {
        throw Error(fmt::format("{}: truncated at byte {} of {} (no footer: the recording was cut short)",
                                path_.string(), at, size));
      }
      unsigned char head[9];
      in.read(reinterpret_cast<char*>(head), 9);
      const Op op = static_cast<Op>(head[0]);
      std::uint64_t length = 0;
      for (int i = 0; i < 8; ++i) length |= static_cast<std::uint64_t>(head[1 + i]) << (8 * i);
      if (length > size - at - 9 || length > kMaxRecordBytes) {
        throw Error(
            fmt::format("{}: the record at byte {} claims {} bytes, past the end of the file (truncated or corrupted)",
                        path_.string(), at, length));
      }
      content.resize(length);
      if (!in.read(content.data(), static_cast<std::streamsize>(length))) {
        throw Error(fmt::format("{}: read failed at byte {}", path_.string(), at));
      }
      where_ = fmt::format("{}: byte {}", path_.string(), at);
      if (!data_ended && op != kDataEnd) {
        data_crc = crc(data_crc, std::string_view(reinterpret_cast<char*>(head), 9));
        data_crc = crc(data_crc, content);
      }
      if (at == kMagicSize && op != kHeader) throw Error(fmt::format("{}: no header record after the magic", where_));
      switch (op) {
        case kDataEnd: {
          In r(content, where_);
          const auto expected = r.le<std::uint32_t>();
          if (expected != 0 && expected != data_crc)
            throw Error(fmt::format("{}: the data section's CRC does not match (corrupted file)", where_));
          data_ended = true;
          break;
        }
        case kFooter:
          footer = true;
          break;
        default:
          if (!data_ended) dataRecord(op, content);
      }
      at += 9 + length;
    }
    if (size - at != kMagicSize || !in.read(magic, kMagicSize) || std::memcmp(magic, kMagic, kMagicSize) != 0) {
      throw Error(fmt::format("{}: no MCAP magic after the footer (corrupted file)", path_.string()));
    }
  }

 private:
  void dataRecord(Op op, std::string_view content) {
    In r(content, where_);
    switch (op) {
      case kHeader:
        s_.profile = r.str();
        s_.library = r.str();
        break;
      case kSchema: {
        Schema sc;
        sc.id = r.le<std::uint16_t>();
        sc.name = r.str();
        sc.encoding = r.str();
        sc.data = r.str();
        if (sc.id != 0) s_.schemas[sc.id] = std::move(sc);
        break;
      }
      case kChannel: {
        Channel ch;
        ch.id = r.le<std::uint16_t>();
        ch.schema_id = r.le<std::uint16_t>();
        ch.topic = r.str();
        ch.message_encoding = r.str();
        ch.metadata = r.map();
        if (ch.schema_id != 0 && !s_.schemas.count(ch.schema_id)) {
          throw Error(fmt::format("{}: channel '{}' names schema {}, which is not defined before it", where_, ch.topic,
                                  ch.schema_id));
        }
        s_.channels[ch.id] = std::move(ch);
        break;
      }
      case kMessage: {
        Message m;
        m.channel_id = r.le<std::uint16_t>();
        m.sequence = r.le<std::uint32_t>();
        m.log_time_ns = r.le<std::uint64_t>();
        m.publish_time_ns = r.le<std::uint64_t>();
        m.data = r.rest();
        const auto ch = s_.channels.find(m.channel_id);
        if (ch == s_.channels.end()) {
          throw Error(fmt::format("{}: a message on channel {}, which is not defined before it", where_, m.channel_id));
        }
        if (s_.messages == 0 || m.log_time_ns < s_.start_ns) s_.start_ns = m.log_time_ns;
        s_.end_ns = std::max(s_.end_ns, m.log_time_ns);
        ++s_.messages;
        ++s_.message_counts[m.channel_id];
        if (on_message_) on_message_(ch->second, m);
        break;
      }
      case kChunk: {
        r.le<std::uint64_t>();
        r.le<std::uint64_t>();
        const auto uncompressed_size = r.le<std::uint64_t>();
        const auto uncompressed_crc = r.le<std::uint32_t>();
        const std::string compression = r.str();
        const std::string_view compressed = r.bytes(r.le<std::uint64_t>());
        const std::string records = decompress(compressed, compression, uncompressed_size, where_);
        if (uncompressed_crc != 0 && crc(0, records) != uncompressed_crc) {
          throw Error(fmt::format("{}: a chunk's CRC does not match (corrupted file)", where_));
        }
        ++s_.chunks;
        if (s_.compression.empty() && s_.chunks == 1)
          s_.compression = compression;
        else if (s_.compression != compression)
          s_.compression = "mixed";
        const std::string chunk_where = where_;
        In inner(records, chunk_where);
        while (!inner.done()) {
          const Op inner_op = static_cast<Op>(inner.u8());
          const std::string_view inner_content = inner.bytes(inner.le<std::uint64_t>());
          if (inner_op != kSchema && inner_op != kChannel && inner_op != kMessage) {
            throw Error(
                fmt::format("{}: a chunk holds a record of type {} (only schemas, channels, messages belong in one)",
                            chunk_where, static_cast<int>(inner_op)));
          }
          dataRecord(inner_op, inner_content);
          where_ = chunk_where;
        }
        break;
      }
      case kMetadata: {
        Metadata md;
        md.name = r.str();
        md.values = r.map();
        s_.metadata.push_back(std::move(md));
        break;
      }
      default:
        break;  // indexes, attachments, statistics: the front-to-back read has no need of them
    }
  }

  const std::filesystem::path& path_;
  Summary& s_;
  const std::function<void(const Channel&, const Message&)>& on_message_;
  std::string where_;
};

}  // namespace

Summary read(const std::filesystem::path& path, const std::function<void(const Channel&, const Message&)>& on_message) {
  Summary s;
  FileReader(path, s, on_message).run();
  return s;
}

}  // namespace stereonav::io::mcap
