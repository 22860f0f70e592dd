#include <unistd.h>

#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "stereonav/core/error.hpp"
#include "stereonav/io/mcap.hpp"

namespace stereonav::io::mcap {
namespace {

std::filesystem::path tempPath(const std::string& name) {
  return std::filesystem::temp_directory_path() / ("stereonav_mcap_test_" + std::to_string(::getpid()) + "_" + name + ".mcap");
}

std::string slurp(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

void spit(const std::filesystem::path& p, const std::string& bytes) { std::ofstream(p, std::ios::binary) << bytes; }

/// 300 messages on two channels, with small chunks (several of them) and a metadata record.
std::filesystem::path writeSample(const std::string& name, Compression compression) {
  const auto path = tempPath(name);
  Writer w(path, WriterOptions{.profile = "", .library = "test", .compression = compression, .zstd_level = 3,
                               .chunk_size_bytes = 2000});
  const auto schema = w.addSchema("test.Thing", "jsonschema", R"({"type": "object"})");
  const auto a = w.addChannel(schema, "/a", "json", {{"k", "v"}});
  const auto b = w.addChannel(schema, "/b", "json");
  w.addMetadata("info", {{"robot", "sim"}, {"seed", "7"}});
  for (int i = 0; i < 300; ++i) w.write(i % 3 == 0 ? b : a, 1000u * static_cast<std::uint64_t>(i), "{\"i\": " + std::to_string(i) + "}");
  w.close();
  return path;
}

TEST(Mcap, ReadsBackWhatItWroteWithAndWithoutCompression) {
  for (const Compression c : {Compression::kNone, Compression::kZstd}) {
    const auto path = writeSample(c == Compression::kZstd ? "zstd" : "none", c);
    std::vector<std::string> a_data;
    std::vector<std::uint32_t> b_sequences;
    const Summary s = read(path, [&](const Channel& ch, const Message& m) {
      if (ch.topic == "/a") a_data.emplace_back(m.data);
      if (ch.topic == "/b") b_sequences.push_back(m.sequence);
    });
    EXPECT_EQ(s.library, "test");
    EXPECT_EQ(s.messages, 300u);
    EXPECT_GT(s.chunks, 3u);
    EXPECT_EQ(s.compression, c == Compression::kZstd ? "zstd" : "");
    ASSERT_EQ(s.channels.size(), 2u);
    EXPECT_EQ(s.channels.at(1).metadata.at("k"), "v");
    EXPECT_EQ(s.schemas.at(1).name, "test.Thing");
    EXPECT_EQ(s.message_counts.at(2), 100u);
    EXPECT_EQ(s.end_ns, 299000u);
    ASSERT_EQ(s.metadata.size(), 1u);
    EXPECT_EQ(s.metadata[0].values.at("seed"), "7");
    ASSERT_EQ(a_data.size(), 200u);
    EXPECT_EQ(a_data[0], "{\"i\": 1}");
    ASSERT_EQ(b_sequences.size(), 100u);
    EXPECT_EQ(b_sequences[99], 99u);  // per-channel sequence numbers
    std::filesystem::remove(path);
  }
}

TEST(Mcap, AnUnclosedWriterLeavesNothingUnderTheTargetName) {
  const auto path = tempPath("unclosed");
  std::filesystem::remove(path);
  {
    Writer w(path);
    w.addSchema("s", "jsonschema", "{}");
  }
  EXPECT_FALSE(std::filesystem::exists(path));
  EXPECT_FALSE(std::filesystem::exists(path.string() + ".tmp"));
}

TEST(Mcap, TruncatedCorruptedAndForeignFilesAreErrorsNamingTheFile) {
  const auto path = writeSample("bad", Compression::kZstd);
  const std::string good = slurp(path);
  const auto bad = tempPath("bad_copy");
  const auto expectError = [&](const std::string& bytes, const std::string& words) {
    spit(bad, bytes);
    try {
      read(bad);
      ADD_FAILURE() << "no error for: " << words;
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find(bad.string()), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find(words), std::string::npos) << e.what();
    }
  };
  expectError(good.substr(0, good.size() / 2), "truncated");
  expectError(good.substr(0, good.size() - 3), "magic");
  expectError("not an mcap file at all", "not an MCAP file");
  std::string flipped = good;
  flipped[good.size() / 3] ^= 0x5A;  // inside a compressed chunk
  spit(bad, flipped);
  EXPECT_THROW(read(bad), Error);
  // A record length past the end of the file is refused before anything is allocated.
  std::string huge = good;
  for (int i = 0; i < 8; ++i) huge[8 + 1 + i] = static_cast<char>(0xFF);
  expectError(huge, "past the end");
  EXPECT_THROW(read(tempPath("does_not_exist")), Error);
  std::filesystem::remove(path);
  std::filesystem::remove(bad);
}

}  // namespace
}  // namespace stereonav::io::mcap
