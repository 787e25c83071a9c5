#include <gtest/gtest.h>

#include "il/core/error.h"
#include "il/core/surface_sampling.h"
#include "il/sph/boundary.h"
#include "il/sph/neighbor_grid.h"

namespace il::sph {
namespace {

TEST(BoundarySampling, CoversEveryFaceAtTheSpacing) {
  const TriangleMesh box = makeBoxMesh(Aabb(Vec3f(0, 0, 0), Vec3f(1, 0.5f, 0.3f)));
  const float s = 0.02f;
  const auto pts = sampleBoundaryParticles(box, s);
  // About area / s^2 points (a square lattice), not more than 1.6x that.
  const double ideal = box.area() / (s * s);
  EXPECT_GT(double(pts.size()), 0.9 * ideal);
  EXPECT_LT(double(pts.size()), 1.6 * ideal);
  // Every point on the surface; no two closer than half the spacing.
  const SurfaceQuery q(box);
  for (const auto& p : pts) EXPECT_LT(q.closest(p).distance, 1e-5f);
  NeighborGrid g;
  g.build(pts, 0.5f * s);
  NeighborLists nl;
  g.query(pts, 0.5f * s, nl, true);
  EXPECT_EQ(nl.pairCount(), 0u);
  // No holes: random surface points have a sample within one spacing.
  const auto far = sampleSurface(box, 2000, 3);
  NeighborGrid all;
  all.build(pts, s);
  std::vector<Vec3f> probes;
  for (const auto& f : far) probes.push_back(f.position(box));
  all.query(probes, s, nl, false);
  for (std::size_t i = 0; i < probes.size(); ++i) EXPECT_GT(nl.count(i), 0u) << i;
}

TEST(BoundarySampling, TriangleSoupWithDuplicatesAndMixedWinding) {
  TriangleMesh soup = makeBoxMesh(Aabb(Vec3f(0, 0, 0), Vec3f(0.4f, 0.4f, 0.4f)));
  soup.append(makeBoxMesh(Aabb(Vec3f(0, 0, 0), Vec3f(0.4f, 0.4f, 0.4f)), true));  // duplicate
  TriangleMesh single = makeBoxMesh(Aabb(Vec3f(0, 0, 0), Vec3f(0.4f, 0.4f, 0.4f)));
  const auto a = sampleBoundaryParticles(soup, 0.02f);
  const auto b = sampleBoundaryParticles(single, 0.02f);
  // The duplicate surface (other winding, so other in-plane grids) mostly merges away.
  EXPECT_LT(double(a.size()), 1.1 * double(b.size()));
}

TEST(BoundaryVolumes, FlatWallVolumeIsSpacingSquaredTimesKernelThickness) {
  // On a regular plane lattice sum_k W_bk is the same everywhere away from the edges, so
  // the volumes there must agree; at the edges (fewer neighbours) they are larger.
  TriangleMesh plane;
  plane.vertices = {Vec3f(0, 0, 0), Vec3f(1, 0, 0), Vec3f(0, 1, 0), Vec3f(1, 1, 0)};
  plane.triangles = {{0, 1, 2}, {1, 3, 2}};
  const Kernel k("cubic_spline", 0.08f);
  const BoundaryObject obj("plane", plane, 0.02f, k);
  float centre = 0, corner = 0;
  for (std::size_t i = 0; i < obj.size(); ++i) {
    const Vec3f p = obj.localPositions()[i];
    if ((p - Vec3f(0.5f, 0.5f, 0)).norm() < 0.05f) centre = obj.volumes()[i];
    if (p.norm() < 1e-6f) corner = obj.volumes()[i];
  }
  EXPECT_GT(centre, 0.f);
  EXPECT_GT(corner, 2.f * centre);
}

TEST(BoundaryObject, MovesRigidly) {
  const Kernel k("cubic_spline", 0.1f);
  BoundaryObject obj("b", makeBoxMesh(Aabb(Vec3f(0, 0, 0), Vec3f(1, 1, 1))), 0.05f, k);
  EXPECT_FALSE(obj.isMoving());
  Affine3f t = Affine3f::Identity();
  t.translate(Vec3f(1, 0, 0));
  obj.setMotion(t, Vec3f(1, 0, 0), Vec3f(0, 0, 2));
  EXPECT_TRUE(obj.isMoving());
  EXPECT_TRUE(obj.velocityAt(Vec3f(2, 0, 0)).isApprox(Vec3f(1, 2, 0)));
  EXPECT_THROW(BoundaryObject("empty", TriangleMesh{}, 0.05f, k), DataError);
}

}  // namespace
}  // namespace il::sph
