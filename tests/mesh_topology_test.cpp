// Half-edge topology (OpenMesh) of meshes whose answer is known by construction.
#include "il/core/mesh_topology.h"

#include <gtest/gtest.h>

namespace il {
namespace {

/// Unit cube [0,1]^3 shifted by `offset`, 12 outward-wound triangles on 8 shared vertices.
TriangleMesh cube(const Vec3f& offset = Vec3f::Zero()) {
  TriangleMesh m;
  for (int i = 0; i < 8; ++i) {
    m.vertices.push_back(Vec3f(float(i & 1), float((i >> 1) & 1), float((i >> 2) & 1)) + offset);
  }
  m.triangles = {{0, 2, 1}, {1, 2, 3}, {4, 5, 6}, {5, 7, 6}, {0, 1, 4}, {1, 5, 4},
                 {2, 6, 3}, {3, 6, 7}, {0, 4, 2}, {2, 4, 6}, {1, 3, 5}, {3, 7, 5}};
  return m;
}

TEST(MeshTopology, ClosedCubeAndItsSoup) {
  const MeshTopology t = analyseTopology(cube());
  EXPECT_TRUE(t.closed());
  EXPECT_EQ(t.vertices, 8u);
  EXPECT_EQ(t.components, 1u);
  EXPECT_EQ(t.boundary_edges, 0u);
  // The same cube as a soup (three vertices of its own per triangle, as STL stores it) is
  // closed once coincident vertices are welded.
  TriangleMesh soup;
  for (const auto& tri : cube().triangles) {
    for (int k = 0; k < 3; ++k) {
      soup.vertices.push_back(cube().vertices[tri[k]]);
    }
    const auto n = std::uint32_t(soup.vertices.size());
    soup.triangles.push_back({n - 3, n - 2, n - 1});
  }
  const MeshTopology s = analyseTopology(soup);
  EXPECT_EQ(s.vertices, 8u);
  EXPECT_TRUE(s.closed());
}

TEST(MeshTopology, HolesPiecesAndNonManifoldEdges) {
  TriangleMesh open = cube();
  open.triangles.pop_back();  // one triangle of the x = 1 face gone: a hole of 3 edges
  const MeshTopology h = analyseTopology(open);
  EXPECT_FALSE(h.closed());
  EXPECT_EQ(h.boundary_edges, 3u);

  TriangleMesh two = cube();
  two.append(cube(Vec3f(3, 0, 0)));
  const MeshTopology p = analyseTopology(two);
  EXPECT_TRUE(p.closed());
  EXPECT_EQ(p.components, 2u);

  // A third triangle on the edge 0-2 of the cube's z = 0 face: no half-edge mesh holds it.
  TriangleMesh fin = cube();
  fin.vertices.emplace_back(-1.f, 0.5f, -1.f);
  fin.triangles.push_back({0, 2, 8});
  const MeshTopology f = analyseTopology(fin);
  EXPECT_FALSE(f.closed());
  EXPECT_GE(f.non_manifold_triangles + f.boundary_edges, 1u);

  // A triangle with a repeated corner after welding.
  TriangleMesh degenerate = cube();
  degenerate.vertices.push_back(degenerate.vertices[0]);
  degenerate.triangles.push_back({0, 8, 1});
  EXPECT_EQ(analyseTopology(degenerate).degenerate_triangles, 1u);
  EXPECT_FALSE(analyseTopology(TriangleMesh{}).closed());
}

}  // namespace
}  // namespace il
