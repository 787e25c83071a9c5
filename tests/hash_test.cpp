#include "il/core/hash.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "il/core/error.h"
#include "il/core/random.h"

namespace il {
namespace {

std::filesystem::path outputDir() {
  const std::filesystem::path dir = std::filesystem::path(IL_TEST_OUTPUT_DIR) / "hash";
  std::filesystem::create_directories(dir);
  return dir;
}

TEST(Hasher, KnownFnv1aVectors) {
  // Reference values of FNV-1a 64 (Fowler, Noll, Vo test suite).
  EXPECT_EQ(Hasher().value(), 0xcbf29ce484222325ull);
  EXPECT_EQ(Hasher().hex(), "cbf29ce484222325");
  EXPECT_EQ(Hasher().update("a").hex(), "af63dc4c8601ec8c");
  EXPECT_EQ(Hasher().update("foobar").hex(), "85944171f73967e8");
  EXPECT_EQ(Hasher().update("foobar").value(), 0x85944171f73967e8ull);
}

TEST(Hasher, IncrementalEqualsOneShot) {
  Hasher pieces;
  pieces.update("foo").update("").update("ba").update("r");
  EXPECT_EQ(pieces.value(), Hasher().update("foobar").value());
  EXPECT_NE(Hasher().update("foobar").value(), Hasher().update("foobaR").value());
}

TEST(Hasher, HexKeepsLeadingZeros) {
  // Search for an input whose hash has a zero top nibble; 1 in 16 does.
  for (int i = 0; i < 1000; ++i) {
    Hasher h;
    h.update(std::to_string(i));
    if ((h.value() >> 60) != 0) continue;
    const std::string hex = h.hex();
    ASSERT_EQ(hex.size(), 16u);
    EXPECT_EQ(hex[0], '0');
    EXPECT_EQ(std::stoull(hex, nullptr, 16), h.value());
    EXPECT_EQ(hex.find_first_not_of("0123456789abcdef"), std::string::npos);
    return;
  }
  FAIL() << "no input with a leading zero nibble found";
}

TEST(Hasher, FileEqualsBytesAcrossChunks) {
  // Larger than the 64 KiB read chunk and not a multiple of it, with NUL bytes.
  std::string bytes(200'003, '\0');
  Rng rng(42);
  for (char& c : bytes) c = static_cast<char>(rng.below(256));
  const auto path = outputDir() / "blob.bin";
  {
    std::ofstream out(path, std::ios::binary);
    out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  }
  EXPECT_EQ(Hasher().updateFile(path).value(), Hasher().update(bytes).value());
  // Mixing file and memory input continues the same stream.
  EXPECT_EQ(Hasher().update("x").updateFile(path).value(), Hasher().update("x" + bytes).value());
}

TEST(Hasher, MissingFileThrowsNamingIt) {
  const auto path = outputDir() / "does_not_exist.bin";
  try {
    Hasher().updateFile(path);
    FAIL() << "no exception";
  } catch (const IoError& e) {
    EXPECT_THAT(e.what(), ::testing::HasSubstr(path.string()));
  }
}

}  // namespace
}  // namespace il
