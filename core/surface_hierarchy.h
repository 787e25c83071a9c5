#pragma once
/// @file
/// @brief Internal to il::SurfaceQuery (core/closest_point.cpp): the 4-wide bounding-volume
/// hierarchy over a mesh's triangles, and its build (binned SAH, then collapsed).

#include <array>
#include <cstdint>
#include <vector>

#include "il/core/mesh.h"

namespace il::detail {

using F4 = Eigen::Array4f;

/// Four triangles in structure-of-arrays form, tested together (one SSE/NEON lane each).
/// A leaf with fewer than four triangles repeats its first one in the spare lanes.
struct Packet {
  F4 ax, ay, az, bx, by, bz, cx, cy, cz;
  F4 nx, ny, nz;                        // unit face normals
  std::array<std::uint32_t, 4> source;  // triangle index in the caller's mesh
  std::uint32_t count = 4;              // lanes in use
};

/// Four child boxes in structure-of-arrays form. child[k] >= 0 is a node index, < 0 is
/// packet ~child[k]; an unused slot has an empty box (lo = +inf), never closer than anything.
struct WideNode {
  F4 loX, loY, loZ, hiX, hiY, hiZ;
  std::array<std::int32_t, 4> child;
};

struct Hierarchy {
  std::vector<WideNode> nodes;  // nodes[0] is the root
  std::vector<Packet> packets;
};

constexpr std::uint32_t kLeafSize = 4;  // one packet
// Surface-area splits can be lopsided, so deeper than this the builder only halves: the
// binary tree is then at most kSahDepth + 31 deep for 2^31 triangles, and the traversal,
// which per level pops one entry and pushes at most four, fits a fixed stack.
constexpr int kSahDepth = 32;
constexpr int kStackSize = 4 * (kSahDepth + 33);

/// @brief Builds the hierarchy over the triangles `order` lists (non-degenerate ones, at
/// least one); reorders `order` in place. O(n log n).
Hierarchy buildSurfaceHierarchy(const TriangleMesh& mesh, std::vector<std::uint32_t>& order);

}  // namespace il::detail
