#pragma once
/// @file
/// @brief Binary trajectory files: frames of particle ids, positions and velocities,
/// appended one by one and readable while they are being written.
///
/// ## Byte layout (version 1; see also docs/trajectory_format.md)
/// All numbers little-endian, no padding, IEEE-754 floats.
///
/// File header, 16 bytes:
/// | offset | type     | value                                  |
/// |--------|----------|----------------------------------------|
/// | 0      | u8[8]    | magic `"ILTRAJ\0\0"` (49 4C 54 52 41 4A 00 00) |
/// | 8      | u32      | version = 1                            |
/// | 12     | u32      | flags = 0 (reserved; readers reject others) |
///
/// Then zero or more frame chunks, each `24 + 32 n` bytes for n particles:
/// | offset   | type        | value                                         |
/// |----------|-------------|-----------------------------------------------|
/// | 0        | u8[4]       | chunk magic `"FRAM"` (46 52 41 4D)             |
/// | 4        | u32         | payload bytes P = 12 + 32 n                    |
/// | 8        | f64         | time_seconds (payload starts here)             |
/// | 16       | u32         | count n                                       |
/// | 20       | u64[n]      | ids                                           |
/// | 20+8n    | f32[3n]     | positions x0 y0 z0 x1 ... (m)                  |
/// | 20+20n   | f32[3n]     | velocities (m/s)                               |
/// | 8+P      | u32         | CRC-32 (zlib `crc32`, poly 0xEDB88320) of the P payload bytes |
///
/// Rules: frame times are finite and strictly increase; ids within a frame are distinct
/// (any order); positions and velocities are finite. The same id in two frames is the same
/// particle.
///
/// ## Readable while being written
/// The file is appended to progressively, so unlike every other output of the library it
/// is NOT written to a temporary file and renamed. The writer emits each chunk with one
/// write and flushes it, so a reader sees whole frames plus at most one torn chunk at the
/// end. A reader treats a trailing chunk that has fewer bytes than it declares as "not
/// written yet": next() returns false and can be called again later to pick it up. A
/// complete chunk that is wrong (bad magic, bad CRC, size not matching its count,
/// non-increasing time, non-finite value, duplicate id) is an IoError naming the file,
/// the frame index and its byte offset.

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <vector>

#include "il/core/particle_view.h"
#include "il/core/types.h"

namespace il::drivers {

/// Version written in the header and the only one readers accept.
inline constexpr std::uint32_t kTrajectoryFormatVersion = 1;
/// Size of the file header (bytes).
inline constexpr std::size_t kTrajectoryHeaderBytes = 16;
/// Chunk bytes outside the per-particle arrays: magic, size, time, count, CRC.
inline constexpr std::size_t kTrajectoryChunkOverheadBytes = 24;

/// One frame of a trajectory file, particles in the file's order.
struct TrajectoryFrame {
  double time_seconds = 0.0;
  std::vector<ParticleId> ids;
  std::vector<Vec3f> positions;   ///< m
  std::vector<Vec3f> velocities;  ///< m/s

  std::size_t size() const { return ids.size(); }
  /// View of the frame's arrays (valid while the frame is unchanged).
  ParticleView view() const { return {ids, positions, velocities}; }
};

/// @brief Appends frames to a trajectory file (creates or truncates it).
///
/// Each frame is flushed, so readers in other threads or processes see it at once.
class TrajectoryWriter {
 public:
  /// @brief Creates `path` (and missing parent folders) and writes the header.
  /// @throw IoError naming the file when it cannot be created or written.
  explicit TrajectoryWriter(const std::filesystem::path& path);
  ~TrajectoryWriter();
  TrajectoryWriter(const TrajectoryWriter&) = delete;
  TrajectoryWriter& operator=(const TrajectoryWriter&) = delete;

  /// @brief Appends one frame and flushes it.
  /// @param timeSeconds frame time (s): finite and greater than the previous frame's.
  /// @param particles the frame's particles; ids distinct.
  /// @throw DataError naming the file when the time does not increase or is not finite,
  ///        the view is inconsistent, a value is not finite, an id repeats, or the frame
  ///        is too large for one chunk (P must fit in u32).
  /// @throw IoError naming the file when the write fails or the writer is closed.
  void writeFrame(double timeSeconds, const ParticleView& particles);

  /// @brief Flushes and closes the file; later calls do nothing.
  /// @throw IoError naming the file when the final flush fails.
  void close();

  std::size_t framesWritten() const { return frames_; }
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
  std::ofstream out_;
  std::vector<unsigned char> chunk_;  // reused encoding buffer
  std::size_t frames_ = 0;
  double lastTime_ = 0.0;
  bool closed_ = false;
};

/// @brief Reads the frames of a trajectory file in order, polling a file still being written.
class TrajectoryReader {
 public:
  /// @brief Opens `path` and checks the header if it is complete (a header still being
  /// written is checked by the first next()).
  /// @throw IoError naming the file when it cannot be opened or its header is wrong
  ///        (magic, version, flags).
  explicit TrajectoryReader(const std::filesystem::path& path);

  /// @brief Reads the next frame into `out`.
  /// @return false at the current end of data (nothing more, or a chunk not fully written
  ///         yet; `out` is untouched). Calling again later reads what has been appended.
  /// @throw IoError naming the file, frame index and byte offset for a corrupt chunk
  ///        (`out` is then unspecified; the reader stays at the bad chunk).
  bool next(TrajectoryFrame& out);

  /// Frames returned so far.
  std::size_t framesRead() const { return frames_; }
  /// Byte offset where the next chunk starts (or will start).
  std::uint64_t byteOffset() const { return offset_; }
  /// True when the last next() returned false because of a partly written chunk or header.
  bool hasPartialTail() const { return partialTail_; }
  const std::filesystem::path& path() const { return path_; }

 private:
  /// Reads up to `count` bytes at `offset` into `dst`; returns the number read.
  std::size_t readAt(std::uint64_t offset, unsigned char* dst, std::size_t count);
  /// Checks the header; false when it is not completely written yet.
  bool readHeader();
  [[noreturn]] void fail(std::uint64_t chunkOffset, const std::string& what) const;

  std::filesystem::path path_;
  std::ifstream in_;
  std::vector<unsigned char> payload_;  // reused chunk buffer
  std::uint64_t offset_ = 0;
  std::size_t frames_ = 0;
  double lastTime_ = 0.0;
  bool headerRead_ = false;
  bool partialTail_ = false;
};

/// @brief Reads every complete frame of `path`; a partly written last chunk is ignored.
/// @throw IoError as TrajectoryReader does.
std::vector<TrajectoryFrame> readAllFrames(const std::filesystem::path& path);

}  // namespace il::drivers
