#pragma once
/// @file
/// @brief Legacy-format binary VTK writers that ParaView opens (`.vtk`).
///
/// All writers are atomic (core/atomic_file.h) and throw IoError naming the file.

#include <cstdint>
#include <filesystem>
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

/// Polylines as POLYDATA: line k joins points [offsets[k], offsets[k+1]). offsets has
/// lineCount + 1 entries, starts at 0 and ends at points.size().
void writePolylines(const std::filesystem::path& path, std::span<const Vec3f> points,
                    std::span<const std::uint32_t> offsets,
                    const std::vector<Field>& pointFields = {},
                    const std::vector<Field>& lineFields = {});

/// Axis-aligned boxes as an UNSTRUCTURED_GRID of VTK_VOXEL cells, with cell fields.
void writeBoxes(const std::filesystem::path& path, std::span<const Aabb> boxes,
                const std::vector<Field>& cellFields = {});

}  // namespace il::vtk
