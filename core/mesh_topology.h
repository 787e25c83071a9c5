#pragma once
/// @file
/// @brief Whether a triangle mesh is a closed surface, as a half-edge mesh sees it.

#include <cstddef>

#include "il/core/mesh.h"

namespace il {

/// @brief Topology of a mesh after welding the vertices that share a position exactly
/// (triangle soups and STL files share none, yet describe closed surfaces).
struct MeshTopology {
  std::size_t vertices = 0;              ///< after welding
  std::size_t triangles = 0;             ///< of the input
  std::size_t degenerate_triangles = 0;  ///< a corner repeated after welding; left out
  /// Triangles a half-edge mesh cannot take: a third face on an edge, or a face wound
  /// against its neighbour across a shared edge.
  std::size_t non_manifold_triangles = 0;
  std::size_t boundary_edges = 0;         ///< edges with one face: holes and open rims
  std::size_t non_manifold_vertices = 0;  ///< fans that touch at a vertex only
  std::size_t components = 0;             ///< edge-connected pieces

  /// Every edge between exactly two consistently wound faces, every vertex one fan: a
  /// watertight surface whose inside is well defined.
  bool closed() const {
    return triangles > 0 && degenerate_triangles == 0 && non_manifold_triangles == 0 &&
           boundary_edges == 0 && non_manifold_vertices == 0;
  }
};

/// @brief Builds an OpenMesh half-edge mesh of `mesh` (vertices welded by position) and
/// counts its defects.
MeshTopology analyseTopology(const TriangleMesh& mesh);

}  // namespace il
