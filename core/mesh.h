#pragma once
/// @file
/// @brief Triangle mesh (indexed, possibly a soup) used for observed objects and drivers.

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "il/core/types.h"

namespace il {

/// @brief Indexed triangle mesh in world units.
///
/// Triangle soups, open meshes, duplicate vertices and degenerate (zero-area) triangles
/// are all valid: algorithms that need area skip degenerate triangles.
struct TriangleMesh {
  std::vector<Vec3f> vertices;
  std::vector<std::array<std::uint32_t, 3>> triangles;

  std::size_t vertexCount() const { return vertices.size(); }
  std::size_t triangleCount() const { return triangles.size(); }

  /// Bounds of all vertices (empty box for an empty mesh).
  Aabb bounds() const;
  /// Total surface area (sum of triangle areas).
  double area() const;
  /// Signed enclosed volume (divergence theorem over the triangles): positive for a closed
  /// surface wound outwards (counter-clockwise seen from outside), meaningless for an open one.
  double signedVolume() const;
  /// Area of triangle t.
  float triangleArea(std::size_t t) const;
  /// Unit face normal of triangle t by the right-hand rule; zero for a degenerate triangle.
  Vec3f faceNormal(std::size_t t) const;

  /// Applies `worldFromObject` to every vertex.
  void transform(const Affine3f& worldFromObject);
  /// Appends `other`, re-indexing its triangles.
  void append(const TriangleMesh& other);

  /// @brief Checks the mesh is usable.
  /// @param source what to name in the message (file path or scene key).
  /// @throw DataError when there are no triangles, a coordinate is not finite, an index is
  ///        out of range, or every triangle is degenerate.
  void validate(const std::string& source) const;
};

}  // namespace il
