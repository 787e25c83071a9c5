#include "il/drivers/trajectory_file.h"

#include <gtest/gtest.h>
#include <sys/resource.h>
#include <zlib.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <string>
#include <vector>

#include "il/core/error.h"
#include "il/core/random.h"

namespace il::drivers {
namespace {

namespace fs = std::filesystem;

fs::path outputPath(const std::string& name) {
  const fs::path dir = fs::path(IL_TEST_OUTPUT_DIR) / "trajectory_file_test";
  fs::create_directories(dir);
  return dir / name;
}

std::vector<unsigned char> readBytes(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

void writeBytes(const fs::path& path, const std::vector<unsigned char>& bytes,
                std::ios::openmode mode = std::ios::trunc) {
  std::ofstream out(path, std::ios::binary | std::ios::out | mode);
  out.write(reinterpret_cast<const char*>(bytes.data()),
            static_cast<std::streamsize>(bytes.size()));
}

TrajectoryFrame randomFrame(double time, std::size_t n, std::uint64_t seed) {
  Rng rng(seed);
  TrajectoryFrame f;
  f.time_seconds = time;
  for (std::size_t i = 0; i < n; ++i) {
    f.ids.push_back(rng.bits() >> 8);  // unsorted, large, distinct with near certainty
    f.positions.emplace_back(rng.uniform(-5, 5), rng.uniform(-5, 5), rng.uniform(-5, 5));
    f.velocities.emplace_back(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1));
  }
  return f;
}

std::vector<TrajectoryFrame> sampleFrames() {
  return {randomFrame(0.0, 5, 1), randomFrame(0.025, 0, 2), randomFrame(0.05, 17, 3),
          randomFrame(1.0 / 3.0, 100, 4)};
}

void writeFrames(const fs::path& path, const std::vector<TrajectoryFrame>& frames) {
  TrajectoryWriter writer(path);
  for (const auto& f : frames) writer.writeFrame(f.time_seconds, f.view());
  writer.close();
}

void expectSameFrame(const TrajectoryFrame& a, const TrajectoryFrame& b) {
  EXPECT_EQ(std::memcmp(&a.time_seconds, &b.time_seconds, sizeof(double)), 0);
  EXPECT_EQ(a.ids, b.ids);
  ASSERT_EQ(a.positions.size(), b.positions.size());
  ASSERT_EQ(a.velocities.size(), b.velocities.size());
  // Bit-exact: compare the raw floats, not with a tolerance. An empty frame's data() may be
  // null, and memcmp of a null pointer is undefined even for 0 bytes (UBSan's nonnull-attribute).
  EXPECT_TRUE(a.positions.empty() ||
              std::memcmp(a.positions.data(), b.positions.data(), a.positions.size() * 12) == 0);
  EXPECT_TRUE(a.velocities.empty() ||
              std::memcmp(a.velocities.data(), b.velocities.data(), a.velocities.size() * 12) == 0);
}

/// Builds a file byte by byte from the documented layout, independently of the writer.
class HandBuiltFile {
 public:
  HandBuiltFile() {
    for (const char c : {'I', 'L', 'T', 'R', 'A', 'J', '\0', '\0'}) bytes_.push_back(c);
    u32(bytes_, 1);
    u32(bytes_, 0);
  }
  /// Appends a frame and returns the byte offset of its chunk.
  std::size_t frame(double time, const std::vector<ParticleId>& ids, const std::vector<float>& xyz,
                    const std::vector<float>& vel) {
    std::vector<unsigned char> payload;
    raw(payload, &time, 8);
    u32(payload, static_cast<std::uint32_t>(ids.size()));
    for (ParticleId id : ids) raw(payload, &id, 8);
    for (float x : xyz) raw(payload, &x, 4);
    for (float v : vel) raw(payload, &v, 4);
    const std::size_t start = bytes_.size();
    for (const char c : {'F', 'R', 'A', 'M'}) bytes_.push_back(c);
    u32(bytes_, static_cast<std::uint32_t>(payload.size()));
    bytes_.insert(bytes_.end(), payload.begin(), payload.end());
    u32(bytes_, static_cast<std::uint32_t>(crc32(0L, payload.data(), payload.size())));
    return start;
  }
  std::vector<unsigned char>& bytes() { return bytes_; }

 private:
  static void raw(std::vector<unsigned char>& out, const void* p, std::size_t n) {
    // The test machine is little-endian, as the format is.
    const auto* c = static_cast<const unsigned char*>(p);
    for (std::size_t i = 0; i < n; ++i) out.push_back(c[i]);
  }
  static void u32(std::vector<unsigned char>& out, std::uint32_t v) { raw(out, &v, 4); }
  std::vector<unsigned char> bytes_;
};

/// Message of the IoError that reading all of `path` throws (empty if none).
std::string readError(const fs::path& path) {
  try {
    readAllFrames(path);
  } catch (const IoError& e) {
    return e.what();
  }
  return "";
}

TEST(TrajectoryFile, RoundTripIsBitExact) {
  const fs::path path = outputPath("round_trip.iltraj");
  const auto frames = sampleFrames();
  writeFrames(path, frames);
  const auto back = readAllFrames(path);
  ASSERT_EQ(back.size(), frames.size());
  for (std::size_t f = 0; f < frames.size(); ++f) {
    SCOPED_TRACE(f);
    expectSameFrame(frames[f], back[f]);
  }
}

TEST(TrajectoryFile, WriterFollowsTheDocumentedLayout) {
  const fs::path path = outputPath("layout.iltraj");
  const auto frames = sampleFrames();
  writeFrames(path, frames);
  HandBuiltFile expected;
  for (const auto& f : frames) {
    std::vector<float> xyz, vel;
    for (std::size_t i = 0; i < f.size(); ++i) {
      for (int c = 0; c < 3; ++c) {
        xyz.push_back(f.positions[i][c]);
        vel.push_back(f.velocities[i][c]);
      }
    }
    expected.frame(f.time_seconds, f.ids, xyz, vel);
  }
  EXPECT_EQ(readBytes(path), expected.bytes());
  std::size_t size = kTrajectoryHeaderBytes;
  for (const auto& f : frames) size += kTrajectoryChunkOverheadBytes + 32 * f.size();
  EXPECT_EQ(fs::file_size(path), size);
}

TEST(TrajectoryFile, ReadsAHandBuiltFile) {
  HandBuiltFile file;
  file.frame(0.5, {7, 3}, {1, 2, 3, 4, 5, 6}, {-1, -2, -3, -4, -5, -6});
  const fs::path path = outputPath("hand_built.iltraj");
  writeBytes(path, file.bytes());
  const auto frames = readAllFrames(path);
  ASSERT_EQ(frames.size(), 1u);
  EXPECT_EQ(frames[0].time_seconds, 0.5);
  EXPECT_EQ(frames[0].ids, (std::vector<ParticleId>{7, 3}));
  EXPECT_EQ(frames[0].positions[1], Vec3f(4, 5, 6));
  EXPECT_EQ(frames[0].velocities[0], Vec3f(-1, -2, -3));
}

TEST(TrajectoryFile, TruncatedTailIsNotYetWrittenThenReadable) {
  const fs::path full = outputPath("full.iltraj");
  const auto frames = sampleFrames();
  writeFrames(full, frames);
  const auto bytes = readBytes(full);
  const std::size_t frame0End = kTrajectoryHeaderBytes + kTrajectoryChunkOverheadBytes + 32 * 5;

  // Cut at several places: inside the header, inside a chunk head, inside a payload.
  for (const std::size_t cut : {std::size_t{5}, frame0End + 3, frame0End + 30, bytes.size() - 1}) {
    SCOPED_TRACE(cut);
    const fs::path path = outputPath("growing.iltraj");
    writeBytes(path, std::vector<unsigned char>(bytes.begin(), bytes.begin() + cut));
    TrajectoryReader reader(path);
    std::vector<TrajectoryFrame> got;
    TrajectoryFrame f;
    while (reader.next(f)) got.push_back(f);
    EXPECT_TRUE(reader.hasPartialTail());
    EXPECT_FALSE(reader.next(f));  // still nothing more: polling is harmless
    EXPECT_LT(got.size(), frames.size());
    EXPECT_EQ(readAllFrames(path).size(), got.size());

    // The writer finishes the file; the same reader picks up the rest.
    writeBytes(path, std::vector<unsigned char>(bytes.begin() + cut, bytes.end()), std::ios::app);
    while (reader.next(f)) got.push_back(f);
    EXPECT_FALSE(reader.hasPartialTail());
    ASSERT_EQ(got.size(), frames.size());
    for (std::size_t k = 0; k < frames.size(); ++k) expectSameFrame(frames[k], got[k]);
  }
}

TEST(TrajectoryFile, ReaderFollowsALiveWriter) {
  const fs::path path = outputPath("live.iltraj");
  const auto frames = sampleFrames();
  TrajectoryWriter writer(path);
  TrajectoryReader reader(path);
  TrajectoryFrame f;
  EXPECT_FALSE(reader.next(f));
  for (const auto& frame : frames) {
    writer.writeFrame(frame.time_seconds, frame.view());
    ASSERT_TRUE(reader.next(f));  // flushed: visible at once
    expectSameFrame(frame, f);
    EXPECT_FALSE(reader.next(f));
  }
  EXPECT_EQ(reader.framesRead(), frames.size());
}

TEST(TrajectoryFile, CorruptedCrcIsAnIoErrorNamingFileAndFrame) {
  const fs::path path = outputPath("bad_crc.iltraj");
  writeFrames(path, sampleFrames());
  auto bytes = readBytes(path);
  // Flip one bit of a position of frame 2 (after frames 0 and 1).
  const std::size_t frame2 = kTrajectoryHeaderBytes + 2 * kTrajectoryChunkOverheadBytes + 32 * 5;
  bytes[frame2 + 20 + 8 * 17 + 5] ^= 0x10;
  writeBytes(path, bytes);

  TrajectoryReader reader(path);
  TrajectoryFrame f;
  EXPECT_TRUE(reader.next(f));
  EXPECT_TRUE(reader.next(f));
  try {
    reader.next(f);
    FAIL() << "expected IoError";
  } catch (const IoError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("bad_crc.iltraj"), std::string::npos) << what;
    EXPECT_NE(what.find("frame 2"), std::string::npos) << what;
    EXPECT_NE(what.find("byte " + std::to_string(frame2)), std::string::npos) << what;
    EXPECT_NE(what.find("CRC"), std::string::npos) << what;
  }
}

TEST(TrajectoryFile, BadMagicIsAnIoError) {
  const fs::path path = outputPath("bad_magic.iltraj");
  writeFrames(path, sampleFrames());
  auto bytes = readBytes(path);
  bytes[kTrajectoryHeaderBytes + 1] = 'X';  // "FXAM"
  writeBytes(path, bytes);
  EXPECT_NE(readError(path).find("frame 0"), std::string::npos);

  bytes = readBytes(path);
  bytes[0] = 'J';
  writeBytes(path, bytes);
  EXPECT_THROW(TrajectoryReader{path}, IoError);
}

TEST(TrajectoryFile, WrongVersionIsAnIoError) {
  HandBuiltFile file;
  file.bytes()[8] = 2;
  const fs::path path = outputPath("version.iltraj");
  writeBytes(path, file.bytes());
  EXPECT_THROW(TrajectoryReader{path}, IoError);
}

TEST(TrajectoryFile, NonIncreasingTimeIsAnError) {
  HandBuiltFile file;
  file.frame(1.0, {1}, {0, 0, 0}, {0, 0, 0});
  file.frame(2.0, {1}, {0, 0, 0}, {0, 0, 0});
  file.frame(2.0, {1}, {0, 0, 0}, {0, 0, 0});
  const fs::path path = outputPath("time.iltraj");
  writeBytes(path, file.bytes());
  const std::string what = readError(path);
  EXPECT_NE(what.find("frame 2"), std::string::npos) << what;
  EXPECT_NE(what.find("time.iltraj"), std::string::npos) << what;

  TrajectoryWriter writer(outputPath("time_writer.iltraj"));
  const auto f = randomFrame(0.0, 3, 9);
  writer.writeFrame(1.0, f.view());
  EXPECT_THROW(writer.writeFrame(1.0, f.view()), DataError);
  EXPECT_THROW(writer.writeFrame(0.5, f.view()), DataError);
  EXPECT_THROW(writer.writeFrame(std::nan(""), f.view()), DataError);
  writer.writeFrame(1.5, f.view());  // the writer is still usable
  EXPECT_EQ(writer.framesWritten(), 2u);
}

TEST(TrajectoryFile, NanIsAnErrorNamingTheFrame) {
  const float nan = std::numeric_limits<float>::quiet_NaN();
  HandBuiltFile file;
  file.frame(0.0, {1, 2}, {0, 0, 0, 1, 1, 1}, {0, 0, 0, 0, 0, 0});
  file.frame(0.1, {1, 2}, {0, 0, 0, 1, nan, 1}, {0, 0, 0, 0, 0, 0});
  const fs::path path = outputPath("nan.iltraj");
  writeBytes(path, file.bytes());
  const std::string what = readError(path);
  EXPECT_NE(what.find("frame 1"), std::string::npos) << what;
  EXPECT_NE(what.find("id 2"), std::string::npos) << what;

  TrajectoryWriter writer(outputPath("nan_writer.iltraj"));
  auto f = randomFrame(0.0, 3, 9);
  f.velocities[1].y() = INFINITY;
  EXPECT_THROW(writer.writeFrame(0.0, f.view()), DataError);
}

TEST(TrajectoryFile, CountNotMatchingPayloadIsAnError) {
  HandBuiltFile file;
  const std::size_t start = file.frame(0.0, {1, 2}, {0, 0, 0, 1, 1, 1}, {0, 0, 0, 0, 0, 0});
  // Claim 3 particles in a payload sized for 2 and fix the CRC so only the count is wrong.
  auto& bytes = file.bytes();
  bytes[start + 16] = 3;
  const std::size_t payload = 12 + 32 * 2;
  const auto crc = static_cast<std::uint32_t>(crc32(0L, bytes.data() + start + 8, payload));
  std::memcpy(bytes.data() + start + 8 + payload, &crc, 4);
  const fs::path path = outputPath("count.iltraj");
  writeBytes(path, bytes);
  EXPECT_NE(readError(path).find("count 3"), std::string::npos) << readError(path);

  // A declared size that no count can give is corruption, not a torn tail.
  bytes[start + 4] = 13;
  writeBytes(path, bytes);
  EXPECT_NE(readError(path).find("payload size 13"), std::string::npos);
}

TEST(TrajectoryFile, DuplicateIdIsAnError) {
  HandBuiltFile file;
  file.frame(0.0, {4, 9, 4}, std::vector<float>(9, 0.f), std::vector<float>(9, 0.f));
  const fs::path path = outputPath("duplicate.iltraj");
  writeBytes(path, file.bytes());
  EXPECT_NE(readError(path).find("id 4 repeats"), std::string::npos);

  TrajectoryWriter writer(outputPath("duplicate_writer.iltraj"));
  auto f = randomFrame(0.0, 3, 9);
  f.ids[2] = f.ids[0];
  EXPECT_THROW(writer.writeFrame(0.0, f.view()), DataError);
}

TEST(TrajectoryFile, WriterRejectsInconsistentViewsAndUseAfterClose) {
  TrajectoryWriter writer(outputPath("closed.iltraj"));
  auto f = randomFrame(0.0, 3, 9);
  ParticleView view = f.view();
  view.velocities = view.velocities.subspan(1);
  EXPECT_THROW(writer.writeFrame(0.0, view), DataError);
  writer.close();
  writer.close();  // idempotent
  EXPECT_THROW(writer.writeFrame(0.0, f.view()), IoError);
}

TEST(TrajectoryFile, MissingFileIsAnIoErrorNamingIt) {
  try {
    TrajectoryReader reader(outputPath("does_not_exist.iltraj"));
    FAIL() << "expected IoError";
  } catch (const IoError& e) {
    EXPECT_NE(std::string(e.what()).find("does_not_exist.iltraj"), std::string::npos);
  }
}

}  // namespace
}  // namespace il::drivers

namespace il::drivers {
namespace {

long peakRssKb() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return usage.ru_maxrss;
}

// Regression (hostile input): a 130-byte file whose chunk claims a 3.2 GB payload made every
// poll allocate and zero 3.2 GB. A claim beyond the file's bytes is a tail not yet written,
// and nothing is allocated for it.
TEST(TrajectoryFile, ChunkClaimingMoreThanTheFileAllocatesNothing) {
  HandBuiltFile file;
  file.frame(0.0, {1}, {0, 0, 0}, {0, 0, 0});
  const std::uint32_t claimed = 12 + 32 * 100'000'000u;  // 3.2 GB
  auto& bytes = file.bytes();
  for (const char c : {'F', 'R', 'A', 'M'}) bytes.push_back(static_cast<unsigned char>(c));
  for (int k = 0; k < 4; ++k) bytes.push_back(static_cast<unsigned char>(claimed >> (8 * k)));
  bytes.resize(bytes.size() + 40, 0);
  const fs::path path = outputPath("claims_3gb.iltraj");
  writeBytes(path, bytes);

  const long before = peakRssKb();
  TrajectoryReader reader(path);
  TrajectoryFrame f;
  ASSERT_TRUE(reader.next(f));
  for (int poll = 0; poll < 20; ++poll) EXPECT_FALSE(reader.next(f));
  EXPECT_TRUE(reader.hasPartialTail());
  EXPECT_LT(peakRssKb() - before, 200 * 1024) << "the reader allocated for the claimed size";
}

}  // namespace
}  // namespace il::drivers
