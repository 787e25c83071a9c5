#include "il/core/mesh_topology.h"

#include <array>
#include <cstdint>
#include <cstring>
#include <unordered_map>
#include <vector>

#include <OpenMesh/Core/Mesh/TriMesh_ArrayKernelT.hh>
#include <OpenMesh/Core/System/omstream.hh>

namespace il {
namespace {

using HalfEdgeMesh = OpenMesh::TriMesh_ArrayKernelT<>;

struct PositionHash {
  std::size_t operator()(const std::array<float, 3>& p) const {
    std::size_t h = 1469598103934665603ull;
    for (const float c : p) {
      std::uint32_t bits = 0;
      std::memcpy(&bits, &c, sizeof bits);
      h = (h ^ bits) * 1099511628211ull;
    }
    return h;
  }
};

}  // namespace

MeshTopology analyseTopology(const TriangleMesh& mesh) {
  // OpenMesh reports every refused face on its error stream; the counts say it here.
  ::omerr().disable();
  MeshTopology t;
  t.triangles = mesh.triangleCount();
  HalfEdgeMesh h;
  // Weld by exact position (+0 and -0 are one position).
  std::unordered_map<std::array<float, 3>, HalfEdgeMesh::VertexHandle, PositionHash> byPosition;
  std::vector<HalfEdgeMesh::VertexHandle> handle(mesh.vertexCount());
  for (std::size_t v = 0; v < mesh.vertexCount(); ++v) {
    const Vec3f& p = mesh.vertices[v];
    const std::array<float, 3> key{p.x() + 0.f, p.y() + 0.f, p.z() + 0.f};
    auto [it, inserted] = byPosition.try_emplace(key);
    if (inserted) it->second = h.add_vertex(HalfEdgeMesh::Point(p.x(), p.y(), p.z()));
    handle[v] = it->second;
  }
  t.vertices = h.n_vertices();
  for (const auto& tri : mesh.triangles) {
    const auto a = handle[tri[0]], b = handle[tri[1]], c = handle[tri[2]];
    if (a == b || b == c || a == c) {
      ++t.degenerate_triangles;
      continue;
    }
    if (!h.add_face(a, b, c).is_valid()) ++t.non_manifold_triangles;
  }
  ::omerr().enable();
  for (const auto e : h.edges()) t.boundary_edges += e.is_boundary();
  for (const auto v : h.vertices()) t.non_manifold_vertices += !v.is_manifold();
  // Components: faces joined across edges.
  std::vector<char> seen(h.n_faces(), 0);
  std::vector<HalfEdgeMesh::FaceHandle> stack;
  for (const auto f : h.faces()) {
    if (seen[f.idx()]) continue;
    ++t.components;
    stack.assign(1, f);
    seen[f.idx()] = 1;
    while (!stack.empty()) {
      const auto g = stack.back();
      stack.pop_back();
      for (const auto n : h.ff_range(g)) {
        if (!seen[n.idx()]) {
          seen[n.idx()] = 1;
          stack.push_back(n);
        }
      }
    }
  }
  return t;
}

}  // namespace il
