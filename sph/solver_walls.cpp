// The distance boundary model's walls (SolverSettings::boundary_model "distance") of
// il::sph::Solver, apart from the stepping: which wall planes each fluid particle sees.
#include <algorithm>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include "il/sph/solver.h"

namespace il::sph {

namespace {

using Range = tbb::blocked_range<std::size_t>;

}  // namespace

void Solver::findWalls() {
  const std::size_t n = fluid_.size();
  wallOffsets_.assign(n + 1, 0);
  walls_.clear();
  if (!wallIntegrals_ || n == 0 || boundaries_.empty()) return;
  const WallIntegrals& wi = *wallIntegrals_;
  // The solid begins at the mesh, and a wall acts on particles closer than h to it. It is
  // packed wallPacking_ times as densely as the fluid's lattice, so that the first fluid
  // layer rests at boundary_rest_distance_factor r (SolverSettings::boundary_model).
  const float reach = support_;
  const float behind = 1e-3f * radius_;  // coplanar within rounding counts as behind
  const bool friction = settings_.boundary_viscosity > 0;  // else no force reads them
  struct Object {
    const BoundaryObject* b;
    Affine3f objectFromWorld;
    Aabb box;  // the mesh's bounds grown by reach, object frame
  };
  std::vector<Object> objects;
  for (const auto& b : boundaries_) {
    Aabb box = b->bounds();
    box.min().array() -= reach;
    box.max().array() += reach;
    objects.push_back({b.get(), b->worldFromObject().inverse(Eigen::Isometry), box});
  }
  // Blocks of particles fill their own buffers, concatenated in order: the contacts do
  // not depend on the thread count.
  constexpr std::size_t kBlock = 2048;
  const std::size_t blocks = (n + kBlock - 1) / kBlock;
  std::vector<std::vector<WallContact>> perBlock(blocks);
  const auto x = fluid_.positions();
  tbb::parallel_for(Range(0, blocks, 1), [&](const Range& r) {
    std::vector<SurfacePoint> hits;
    struct Plane {
      WallContact contact;
      Vec3f faceNormal;  // world
      Vec3f point;       // the closest point, world
      float share;       // the plane's own density integral
    };
    std::vector<Plane> planes;
    struct Candidate {
      Vec3f dir, face, point;   // world frame
      const SurfacePoint* hit;  // null once it joined a plane or started one
    };
    std::vector<Candidate> candidates;
    for (std::size_t blk = r.begin(); blk != r.end(); ++blk) {
      std::vector<WallContact>& out = perBlock[blk];
      for (std::size_t i = blk * kBlock; i < std::min(n, (blk + 1) * kBlock); ++i) {
        // The walls' planes in reach. Triangles join the plane of a nearer one whose
        // face normal or closest-point direction is within 35 degrees of theirs: a
        // tessellated flat or gently curved wall is one plane, and so is a convex edge
        // (its two faces share the closest point); a concave corner is two or three.
        planes.clear();
        for (std::size_t o = 0; o < objects.size(); ++o) {
          const Object& obj = objects[o];
          const Vec3f local = obj.objectFromWorld * x[i];
          if (!obj.box.contains(local)) continue;
          obj.b->surface().within(local, reach, hits);
          const Affine3f& wfo = obj.b->worldFromObject();
          // Directions of every hit, world frame: the distance field's gradient (on the
          // surface itself the face normal) and the face normal.
          candidates.clear();
          for (const SurfacePoint& q : hits)
            candidates.push_back({wfo.linear() * (q.distance > 1e-6f * radius_
                                                      ? Vec3f((local - q.point) / q.distance)
                                                      : q.normal),
                                  wfo.linear() * q.normal, wfo * q.point, &q});
          // Nearest first: the nearest hit that joins no plane yet starts one, until every
          // hit has joined (a selection, not a sort: a particle has few planes and many
          // hits). A hit joins a plane whose face normal or closest-point direction is
          // within 35 degrees of its own, or that it lies behind: the other walls of a
          // concave corner rise in front of the nearest one, while the far facets of a
          // convex body (a tube, a box's other sides) lie behind its tangent plane and are
          // already inside its half-space.
          for (;;) {
            Candidate* best = nullptr;
            for (Candidate& c : candidates) {
              if (!c.hit) continue;
              constexpr float kSameDirection = 0.819f;  // cos 35 degrees
              bool joined = false;
              for (const Plane& p : planes)
                joined = joined || p.faceNormal.dot(c.face) > kSameDirection ||
                         p.contact.normal.dot(c.dir) > kSameDirection ||
                         p.contact.normal.dot(c.point - p.point) <= behind;
              if (joined) {
                c.hit = nullptr;
              } else if (!best || c.hit->distance < best->hit->distance ||
                         (c.hit->distance == best->hit->distance &&
                          c.hit->triangle < best->hit->triangle)) {
                best = &c;
              }
            }
            if (!best) break;
            const SurfacePoint& q = *best->hit;
            Plane p;
            p.faceNormal = best->face;
            p.point = best->point;
            WallContact& w = p.contact;
            w.normal = best->dir;
            w.velocity = obj.b->velocityAt(wfo * q.point);
            w.distance = q.distance;
            w.object = std::uint32_t(o);
            w.triangle = q.triangle;
            p.share = wi.density(w.distance);
            planes.push_back(p);
            best->hit = nullptr;
          }
        }
        // The planes' half-spaces together: 1 - prod_k (1 - D_k), exact for orthogonal
        // walls under a separable kernel and close to it for the others. Each contact
        // carries its part of the total (the density in sequence, the derivatives with
        // the other planes' complements), so that sums over contacts give the total.
        float before = 1.f;  // prod_{j<k} (1 - D_j)
        for (std::size_t k = 0; k < planes.size(); ++k) {
          float others = 1.f;  // prod_{j != k} (1 - D_j)
          for (std::size_t j = 0; j < planes.size(); ++j)
            if (j != k) others *= 1.f - planes[j].share;
          // The union is filled at the walls' packing; the neighbour count stays the
          // lattice's (the free-surface tests count sites, not mass).
          WallContact w = planes[k].contact;
          w.density = wallPacking_ * before * planes[k].share;
          w.gradient = -wallPacking_ * others * wi.densitySlope(w.distance) * w.normal;
          w.neighbors = others * wi.neighbourCount(w.distance);
          if (friction) {
            w.frictionNormal = wallPacking_ * others * wi.frictionNormal(w.distance);
            w.frictionTangential = wallPacking_ * others * wi.frictionTangential(w.distance);
          }
          before *= 1.f - planes[k].share;
          out.push_back(w);
          ++wallOffsets_[i + 1];
        }
      }
    }
  });
  for (std::size_t i = 0; i < n; ++i) wallOffsets_[i + 1] += wallOffsets_[i];
  walls_.reserve(wallOffsets_[n]);
  for (const auto& b : perBlock) walls_.insert(walls_.end(), b.begin(), b.end());
}

}  // namespace il::sph
