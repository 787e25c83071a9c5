#pragma once
/// @file
/// @brief Loading and saving triangle meshes.

#include <filesystem>
#include <span>
#include <string_view>

#include "il/core/mesh.h"

namespace il {

/// @brief Loads a mesh from OBJ (tinyobjloader), PLY (ascii or binary), OFF (ascii or
/// Geomview binary) or STL (ascii or binary); the extension, in any case, picks the format.
///
/// Polygons are fan-triangulated. Non-manifold input (triangle soups) is kept whole: no face
/// is dropped and the file's vertex order is kept (STL corners are welded where bit-equal).
/// The result is validated (see TriangleMesh::validate).
/// @throw IoError when the file is missing, unreadable, malformed or truncated, or of an
///        unknown extension.
/// @throw DataError when the file is empty or holds no usable triangles, a face has fewer
///        than 3 corners, an index is out of range, or a coordinate is not finite.
TriangleMesh loadMesh(const std::filesystem::path& path);

/// True when `path`'s extension (any case) is one loadMesh reads: .obj, .ply, .off, .stl.
bool isMeshFile(const std::filesystem::path& path);

/// @brief Writes a binary PLY with optional per-vertex scalar and RGB colour, atomically.
/// @param scalars empty, or one value per vertex (written as property `float <scalarName>`).
/// @param colors empty, or one RGB triple (0..255) per vertex.
/// @param scalarName the scalar's property name: letters, digits and `_`, not one of the
///        other vertex properties (x, y, z, red, green, blue).
/// @throw DataError when a size or index does not match the mesh, or for a bad scalarName.
void savePly(const std::filesystem::path& path, const TriangleMesh& mesh,
             std::span<const float> scalars = {},
             std::span<const std::array<std::uint8_t, 3>> colors = {},
             std::string_view scalarName = "scalar");

}  // namespace il
