#include "il/drivers/trajectory_file.h"

#include <zlib.h>

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstring>
#include <functional>
#include <limits>
#include <sstream>
#include <string>
#include <system_error>

#include "il/core/error.h"

namespace il::drivers {

namespace {

constexpr std::array<unsigned char, 8> kFileMagic = {'I', 'L', 'T', 'R', 'A', 'J', 0, 0};
constexpr std::array<unsigned char, 4> kChunkMagic = {'F', 'R', 'A', 'M'};
constexpr std::size_t kChunkHeadBytes = 8;      // magic + payload size
constexpr std::size_t kPayloadFixedBytes = 12;  // time + count
constexpr std::size_t kBytesPerParticle = 8 + 12 + 12;

// Explicit little-endian encoding keeps the format independent of the host byte order;
// on little-endian hosts the compiler reduces these to plain loads and stores.
void putU32(unsigned char* p, std::uint32_t v) {
  for (int b = 0; b < 4; ++b) p[b] = static_cast<unsigned char>(v >> (8 * b));
}
void putU64(unsigned char* p, std::uint64_t v) {
  for (int b = 0; b < 8; ++b) p[b] = static_cast<unsigned char>(v >> (8 * b));
}
std::uint32_t getU32(const unsigned char* p) {
  std::uint32_t v = 0;
  for (int b = 0; b < 4; ++b) v |= static_cast<std::uint32_t>(p[b]) << (8 * b);
  return v;
}
std::uint64_t getU64(const unsigned char* p) {
  std::uint64_t v = 0;
  for (int b = 0; b < 8; ++b) v |= static_cast<std::uint64_t>(p[b]) << (8 * b);
  return v;
}
void putF32(unsigned char* p, float v) {
  putU32(p, std::bit_cast<std::uint32_t>(v));
}
float getF32(const unsigned char* p) {
  return std::bit_cast<float>(getU32(p));
}

std::uint32_t crcOf(const unsigned char* data, std::size_t size) {
  // zlib's crc32 takes a uInt length; feed it in pieces so payloads of any size work.
  uLong crc = crc32(0L, Z_NULL, 0);
  while (size > 0) {
    const auto piece = static_cast<uInt>(std::min<std::size_t>(size, 1u << 30));
    crc = crc32(crc, data, piece);
    data += piece;
    size -= piece;
  }
  return static_cast<std::uint32_t>(crc);
}

/// Index of the first repeated id, or ids.size() when all are distinct.
std::size_t firstDuplicate(std::span<const ParticleId> ids) {
  // Files written from sorted buffers skip the sort.
  if (std::adjacent_find(ids.begin(), ids.end(), std::greater_equal<>()) == ids.end()) {
    return ids.size();
  }
  std::vector<ParticleId> sorted(ids.begin(), ids.end());
  std::sort(sorted.begin(), sorted.end());
  const auto dup = std::adjacent_find(sorted.begin(), sorted.end());
  if (dup == sorted.end()) return ids.size();
  return static_cast<std::size_t>(std::find(ids.begin(), ids.end(), *dup) - ids.begin());
}

std::string quoted(const std::filesystem::path& path) {
  // Built by appending: GCC 12 at -O3 warns falsely (-Wrestrict) on "'" + string.
  std::string text(1, '\'');
  text.append(path.string()).push_back('\'');
  return text;
}

std::string hex(std::uint32_t v) {
  std::ostringstream s;
  s << "0x" << std::hex << v;
  return s.str();
}

}  // namespace

// ---------------------------------------------------------------------------------------
// Writer

TrajectoryWriter::TrajectoryWriter(const std::filesystem::path& path) : path_(path) {
  if (path_.has_parent_path()) {
    std::error_code ec;
    std::filesystem::create_directories(path_.parent_path(), ec);
    if (ec) {
      throw IoError("trajectory file " + quoted(path_) + ": cannot create folder: " + ec.message());
    }
  }
  out_.open(path_, std::ios::binary | std::ios::out | std::ios::trunc);
  if (!out_) throw IoError("trajectory file " + quoted(path_) + ": cannot create");
  std::array<unsigned char, kTrajectoryHeaderBytes> header{};
  std::memcpy(header.data(), kFileMagic.data(), kFileMagic.size());
  putU32(header.data() + 8, kTrajectoryFormatVersion);
  putU32(header.data() + 12, 0);
  out_.write(reinterpret_cast<const char*>(header.data()), header.size());
  out_.flush();
  if (!out_) throw IoError("trajectory file " + quoted(path_) + ": cannot write the header");
}

TrajectoryWriter::~TrajectoryWriter() {
  try {
    close();
  } catch (const Error&) {
    // A destructor must not throw; callers who care about the final flush call close().
  }
}

void TrajectoryWriter::writeFrame(double timeSeconds, const ParticleView& particles) {
  const std::string where =
      "trajectory file " + quoted(path_) + ", frame " + std::to_string(frames_);
  if (closed_) throw IoError(where + ": writer is closed");
  if (!std::isfinite(timeSeconds)) {
    throw DataError(where + ": time " + std::to_string(timeSeconds) + " is not finite");
  }
  if (frames_ > 0 && !(timeSeconds > lastTime_)) {
    throw DataError(where + ": time " + std::to_string(timeSeconds) +
                    " s does not increase (previous frame " + std::to_string(lastTime_) + " s)");
  }
  if (!particles.consistent()) {
    throw DataError(where + ": particle arrays differ in length (" +
                    std::to_string(particles.ids.size()) + " ids, " +
                    std::to_string(particles.positions.size()) + " positions, " +
                    std::to_string(particles.velocities.size()) + " velocities)");
  }
  const std::size_t n = particles.size();
  if (n > (std::numeric_limits<std::uint32_t>::max() - kPayloadFixedBytes) / kBytesPerParticle) {
    throw DataError(where + ": " + std::to_string(n) + " particles do not fit in one chunk");
  }
  for (std::size_t i = 0; i < n; ++i) {
    if (!particles.positions[i].allFinite() || !particles.velocities[i].allFinite()) {
      throw DataError(where + ": particle id " + std::to_string(particles.ids[i]) +
                      " has a non-finite position or velocity");
    }
  }
  if (const std::size_t dup = firstDuplicate(particles.ids); dup < n) {
    throw DataError(where + ": particle id " + std::to_string(particles.ids[dup]) + " repeats");
  }

  const std::size_t payload = kPayloadFixedBytes + kBytesPerParticle * n;
  chunk_.resize(kChunkHeadBytes + payload + 4);
  unsigned char* p = chunk_.data();
  std::memcpy(p, kChunkMagic.data(), kChunkMagic.size());
  putU32(p + 4, static_cast<std::uint32_t>(payload));
  unsigned char* body = p + kChunkHeadBytes;
  putU64(body, std::bit_cast<std::uint64_t>(timeSeconds));
  putU32(body + 8, static_cast<std::uint32_t>(n));
  unsigned char* ids = body + kPayloadFixedBytes;
  unsigned char* pos = ids + 8 * n;
  unsigned char* vel = pos + 12 * n;
  for (std::size_t i = 0; i < n; ++i) {
    putU64(ids + 8 * i, particles.ids[i]);
    for (int c = 0; c < 3; ++c) {
      putF32(pos + 12 * i + 4 * c, particles.positions[i][c]);
      putF32(vel + 12 * i + 4 * c, particles.velocities[i][c]);
    }
  }
  putU32(body + payload, crcOf(body, payload));

  // One write per chunk, then a flush: a concurrent reader sees whole chunks and at most
  // one torn chunk at the end, which it treats as not written yet.
  out_.write(reinterpret_cast<const char*>(chunk_.data()),
             static_cast<std::streamsize>(chunk_.size()));
  out_.flush();
  if (!out_) throw IoError(where + ": write failed");
  lastTime_ = timeSeconds;
  ++frames_;
}

void TrajectoryWriter::close() {
  if (closed_) return;
  closed_ = true;
  out_.flush();
  const bool ok = static_cast<bool>(out_);
  out_.close();
  if (!ok || out_.fail()) throw IoError("trajectory file " + quoted(path_) + ": close failed");
}

// ---------------------------------------------------------------------------------------
// Reader

TrajectoryReader::TrajectoryReader(const std::filesystem::path& path) : path_(path) {
  in_.open(path_, std::ios::binary | std::ios::in);
  if (!in_) throw IoError("trajectory file " + quoted(path_) + ": cannot open");
  readHeader();
}

std::size_t TrajectoryReader::readAt(std::uint64_t offset, unsigned char* dst, std::size_t count) {
  // A previous short read leaves eof/fail set; clearing and seeking makes the stream ask
  // the OS again, which is how bytes appended by a writer become visible.
  in_.clear();
  in_.seekg(static_cast<std::streamoff>(offset), std::ios::beg);
  if (!in_) {
    in_.clear();
    return 0;
  }
  in_.read(reinterpret_cast<char*>(dst), static_cast<std::streamsize>(count));
  const auto got = static_cast<std::size_t>(in_.gcount());
  in_.clear();
  return got;
}

bool TrajectoryReader::readHeader() {
  if (headerRead_) return true;
  std::array<unsigned char, kTrajectoryHeaderBytes> header{};
  const std::size_t got = readAt(0, header.data(), header.size());
  const std::size_t magicBytes = std::min(got, kFileMagic.size());
  if (std::memcmp(header.data(), kFileMagic.data(), magicBytes) != 0) {
    throw IoError("trajectory file " + quoted(path_) + ": not a trajectory file (bad magic)");
  }
  if (got < header.size()) return false;
  const std::uint32_t version = getU32(header.data() + 8);
  if (version != kTrajectoryFormatVersion) {
    throw IoError("trajectory file " + quoted(path_) + ": unsupported version " +
                  std::to_string(version) + " (this reader knows " +
                  std::to_string(kTrajectoryFormatVersion) + ")");
  }
  const std::uint32_t flags = getU32(header.data() + 12);
  if (flags != 0) {
    throw IoError("trajectory file " + quoted(path_) + ": unknown flags " + hex(flags));
  }
  headerRead_ = true;
  offset_ = kTrajectoryHeaderBytes;
  return true;
}

void TrajectoryReader::fail(std::uint64_t chunkOffset, const std::string& what) const {
  throw IoError("trajectory file " + quoted(path_) + ", frame " + std::to_string(frames_) +
                " at byte " + std::to_string(chunkOffset) + ": " + what);
}

bool TrajectoryReader::next(TrajectoryFrame& out) {
  partialTail_ = false;
  if (!readHeader()) {
    partialTail_ = true;
    return false;
  }
  std::array<unsigned char, kChunkHeadBytes> head{};
  const std::size_t got = readAt(offset_, head.data(), head.size());
  if (got == 0) return false;
  // A torn write only ever leaves a prefix of the right bytes, so a wrong magic byte is
  // corruption even when the chunk head is incomplete.
  const std::size_t magicBytes = std::min(got, kChunkMagic.size());
  if (std::memcmp(head.data(), kChunkMagic.data(), magicBytes) != 0) {
    fail(offset_, "bad chunk magic (expected \"FRAM\")");
  }
  if (got < head.size()) {
    partialTail_ = true;
    return false;
  }
  const std::uint32_t payload = getU32(head.data() + 4);
  if (payload < kPayloadFixedBytes || (payload - kPayloadFixedBytes) % kBytesPerParticle != 0) {
    fail(offset_,
         "payload size " + std::to_string(payload) + " is not 12 + 32 * count for any count");
  }
  // What the file holds now bounds what may be allocated: a chunk that claims more is a
  // tail still being written (or a corrupt size), never a reason to allocate gigabytes.
  std::error_code ec;
  const std::uint64_t fileBytes = std::filesystem::file_size(path_, ec);
  if (ec || offset_ + kChunkHeadBytes + std::uint64_t{payload} + 4 > fileBytes) {
    partialTail_ = true;
    return false;
  }
  payload_.resize(std::size_t{payload} + 4);
  const std::size_t body = readAt(offset_ + kChunkHeadBytes, payload_.data(), payload_.size());
  if (body < payload_.size()) {
    partialTail_ = true;
    return false;
  }

  const unsigned char* p = payload_.data();
  const std::uint32_t stored = getU32(p + payload);
  const std::uint32_t computed = crcOf(p, payload);
  if (stored != computed) {
    fail(offset_, "CRC mismatch (stored " + hex(stored) + ", computed " + hex(computed) + ")");
  }
  const double time = std::bit_cast<double>(getU64(p));
  const std::uint32_t count = getU32(p + 8);
  if (std::size_t{payload} != kPayloadFixedBytes + kBytesPerParticle * count) {
    fail(offset_, "count " + std::to_string(count) + " does not match payload size " +
                      std::to_string(payload));
  }
  if (!std::isfinite(time)) fail(offset_, "time is not finite");
  if (frames_ > 0 && !(time > lastTime_)) {
    fail(offset_, "time " + std::to_string(time) + " s does not increase (previous frame " +
                      std::to_string(lastTime_) + " s)");
  }

  // Decoding into `out` reuses its capacity frame after frame.
  TrajectoryFrame& frame = out;
  frame.time_seconds = time;
  frame.ids.resize(count);
  frame.positions.resize(count);
  frame.velocities.resize(count);
  const unsigned char* ids = p + kPayloadFixedBytes;
  const unsigned char* pos = ids + 8 * std::size_t{count};
  const unsigned char* vel = pos + 12 * std::size_t{count};
  for (std::size_t i = 0; i < count; ++i) {
    frame.ids[i] = getU64(ids + 8 * i);
    for (int c = 0; c < 3; ++c) {
      frame.positions[i][c] = getF32(pos + 12 * i + 4 * c);
      frame.velocities[i][c] = getF32(vel + 12 * i + 4 * c);
    }
    if (!frame.positions[i].allFinite()) {
      fail(offset_, "particle id " + std::to_string(frame.ids[i]) + " has a non-finite position");
    }
    if (!frame.velocities[i].allFinite()) {
      fail(offset_, "particle id " + std::to_string(frame.ids[i]) + " has a non-finite velocity");
    }
  }
  if (const std::size_t dup = firstDuplicate(frame.ids); dup < count) {
    fail(offset_, "particle id " + std::to_string(frame.ids[dup]) + " repeats");
  }

  lastTime_ = time;
  offset_ += kChunkHeadBytes + payload_.size();
  ++frames_;
  return true;
}

std::vector<TrajectoryFrame> readAllFrames(const std::filesystem::path& path) {
  TrajectoryReader reader(path);
  std::vector<TrajectoryFrame> frames;
  TrajectoryFrame frame;
  while (reader.next(frame)) frames.push_back(std::move(frame));
  return frames;
}

}  // namespace il::drivers
