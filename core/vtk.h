#pragma once
/// @file
/// @brief Legacy-format binary VTK writers that ParaView opens (`.vtk`).
///
/// All writers are atomic (core/atomic_file.h) and throw IoError naming the file.

#include <cstdint>
#include <filesystem>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "il/core/mesh.h"

namespace il::vtk {

/// A named per-point or per-cell array: 1 (scalar) or 3 (vector) components.
struct Field {
  std::string name;
  int components = 1;
  std::vector<float> values;  ///< size = count * components
};

/// Triangle mesh as POLYDATA with optional point fields.
void writeMesh(const std::filesystem::path& path, const TriangleMesh& mesh,
               const std::vector<Field>& pointFields = {});

/// Points (one VTK_VERTEX each) as POLYDATA with point fields.
void writePoints(const std::filesystem::path& path, std::span<const Vec3f> points,
                 const std::vector<Field>& pointFields = {});

/// @brief Particle ids as float arrays ParaView colours by: "id" (the low 24 bits, exact in
/// a float) and, when some id is 2^24 or more, "id_high" (the bits above).
std::vector<Field> idFields(std::span<const std::uint64_t> ids);

/// Motion particles (a ParticleView's arrays) as points with "velocity" and the id fields.
void writeParticles(const std::filesystem::path& path, std::span<const std::uint64_t> ids,
                    std::span<const Vec3f> positions, std::span<const Vec3f> velocities);

/// Polylines as POLYDATA: line k joins points [offsets[k], offsets[k+1]). offsets has
/// lineCount + 1 entries, starts at 0 and ends at points.size().
void writePolylines(const std::filesystem::path& path, std::span<const Vec3f> points,
                    std::span<const std::uint32_t> offsets,
                    const std::vector<Field>& pointFields = {},
                    const std::vector<Field>& lineFields = {});

/// Axis-aligned boxes as an UNSTRUCTURED_GRID of VTK_VOXEL cells, with cell fields.
void writeBoxes(const std::filesystem::path& path, std::span<const Aabb> boxes,
                const std::vector<Field>& cellFields = {});

/// @brief When the frames of a series are due: frame k belongs at k / fps and is taken
/// at the first step at or after that time, once (frames a long step skips are not taken).
class FrameSchedule {
 public:
  explicit FrameSchedule(double framesPerSecond) : fps_(framesPerSecond) {}
  /// The frame due at `seconds` (the last one passed since the previous call), if any.
  std::optional<std::size_t> due(double seconds);

 private:
  double fps_;
  std::size_t next_ = 0;
};

/// @brief The frames of one time series and their times, indexed for ParaView.
///
/// ParaView (5.5 and later) opens `<stem>.vtk.series`, a JSON list of the frame files with
/// their times, as one dataset whose time is the simulation's, in seconds; opening the
/// frames themselves as a numbered group would show 0, 1, 2 ... instead. Each add()
/// rewrites the index atomically, so a run that stops early leaves an index of the frames
/// it wrote.
class FrameSeries {
 public:
  /// Frames are `<directory>/<stem>_NNNNNN.vtk`.
  FrameSeries(std::filesystem::path directory, std::string stem);

  /// Path of frame `index`; creates the directory.
  std::filesystem::path framePath(std::size_t index) const;
  /// Records that frame `index`, already written, holds time `seconds`; rewrites the index.
  void add(std::size_t index, double seconds);
  std::size_t size() const { return files_.size(); }
  std::filesystem::path indexPath() const { return directory_ / (stem_ + ".vtk.series"); }

 private:
  std::filesystem::path directory_;
  std::string stem_;
  std::vector<std::pair<std::string, double>> files_;
};

}  // namespace il::vtk
