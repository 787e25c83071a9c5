// The leak guard of il::sph::Solver (see the class comment), apart from the stepping.
#include <algorithm>
#include <cmath>

#include <tbb/blocked_range.h>
#include <tbb/parallel_reduce.h>

#include "il/sph/solver.h"

namespace il::sph {

namespace {

using Range = tbb::blocked_range<std::size_t>;

// Where segment p -> q crosses triangle (a, b, c): the segment parameter in [0, 1], or a
// negative value when it does not (Moeller & Trumbore 1997). Edges count as inside
// (tolerance eps on the barycentrics), so a crossing through a shared edge is found.
float segmentCrossesTriangle(const Vec3f& p, const Vec3f& q, const Vec3f& a, const Vec3f& b,
                             const Vec3f& c) {
  const Vec3f dir = q - p, e1 = b - a, e2 = c - a;
  const Vec3f h = dir.cross(e2);
  const float det = e1.dot(h);
  if (std::abs(det) < 1e-12f) return -1.f;  // parallel (or no motion)
  const float inv = 1.f / det, eps = 1e-4f;
  const Vec3f s = p - a;
  const float u = inv * s.dot(h);
  if (u < -eps || u > 1.f + eps) return -1.f;
  const Vec3f k = s.cross(e1);
  const float w = inv * dir.dot(k);
  if (w < -eps || u + w > 1.f + eps) return -1.f;
  const float t = inv * e2.dot(k);
  return (t >= 0.f && t <= 1.f) ? t : -1.f;
}

}  // namespace

Solver::FarMovers Solver::findFarMovers(float minDistance) const {
  // Boundary samples are 1.5 r apart, so every surface point has one within about 2 r
  // (conservative). A particle without boundary neighbours at the step's start was then at
  // least h - 2 r from every surface (and without walls, at least h from every mesh of the
  // distance model); the guard can concern it only if it moved more than that minus the
  // minimum distance. Such moves are rare (a pressure kick, a user force): the triangles
  // near their path are looked up at points along it spaced 2 (h - 2 r) apart, ending at
  // the new position, so that every surface point within the minimum distance of the
  // path, or crossed by it, has a sample within h of a lookup point (particle
  // boundaries), or is near a lookup point's closest triangle (distance model).
  FarMovers far;
  const auto x = fluid_.positions();
  // With support_factor 2 (the smallest allowed) cover is 0: every move counts.
  const float cover = std::max(0.f, support_ - 2.f * radius_);
  const float threshold = std::max(0.f, cover - minDistance);
  const float spacing = std::max(2.f * cover, radius_);
  // Far beyond any physical step the particle has blown up (checkFinite or the CFL limit
  // stop the run); the lookups are capped so that one such particle cannot stall the step.
  constexpr int kMaxLookups = 64;
  std::vector<Vec3f> lookups;
  std::vector<std::uint32_t> lookupCount;
  for (std::size_t i = 0; i < x.size(); ++i) {
    if (fb_.count(i) != 0 || wallOffsets_[i + 1] != wallOffsets_[i]) continue;
    const Vec3f path = x[i] - xOld_[i];
    const float length = path.norm();
    if (!(length > threshold)) continue;
    const int m = std::clamp(int(std::ceil(length / spacing)), 1, kMaxLookups);
    for (int k = 1; k <= m; ++k) lookups.push_back(xOld_[i] + (float(k) / float(m)) * path);
    far.particles.push_back(std::uint32_t(i));
    lookupCount.push_back(std::uint32_t(m));
  }
  far.offsets.assign(far.particles.size() + 1, 0);
  if (far.particles.empty()) return far;
  NeighborLists perLookup;
  boundaryGrid_.query(lookups, support_, perLookup, /*excludeSelf=*/false);
  // Distance-model meshes: each one's object-from-world transform, for its lookups.
  std::vector<Affine3f> wallFrames;
  if (wallIntegrals_)
    for (const auto& b : boundaries_)
      wallFrames.push_back(b->worldFromObject().inverse(Eigen::Isometry));
  // One row per far particle: the candidates of all its lookups (duplicates are harmless,
  // the guard dedupes them).
  std::size_t row = 0;
  for (std::size_t f = 0; f < far.particles.size(); ++f) {
    for (std::uint32_t k = 0; k < lookupCount[f]; ++k, ++row) {
      for (std::uint32_t b : perLookup.of(row))
        far.candidates.push_back({bObject_[b], bTriangle_[b]});
      for (std::size_t o = 0; o < wallFrames.size(); ++o)
        if (const auto q =
                boundaries_[o]->surface().closestWithin(wallFrames[o] * lookups[row], support_))
          far.candidates.push_back({std::uint32_t(o), q->triangle});
    }
    far.offsets[f + 1] = std::uint32_t(far.candidates.size());
  }
  return far;
}

void Solver::correctBoundaryPenetration() {
  if (!settings_.boundary_correction || boundaries_.empty()) {
    stats_.correctedParticles = 0;
    return;
  }
  const auto x = fluid_.positions();
  const auto v = fluid_.velocities();
  const float dmin = float(settings_.boundary_min_distance_factor) * radius_;
  const float drest = float(settings_.boundary_rest_distance_factor) * radius_;
  // Never further from the wall than the particle was at the step's start: the guard
  // undoes a penetration, it does not teleport particles into the fluid.
  const auto placement = [&](float oldDistance) {
    return std::clamp(oldDistance, dmin, std::max(dmin, drest));
  };
  const FarMovers far = findFarMovers(dmin);
  const std::size_t corrected = tbb::parallel_reduce(
      Range(0, fluid_.size()), std::size_t(0),
      [&](const Range& r, std::size_t count) {
        constexpr int kMaxObjects = 8, kMaxTriangles = 64;
        for (std::size_t i = r.begin(); i != r.end(); ++i) {
          // The objects and triangles of this particle's boundary neighbours and walls at
          // the step's start, or those looked up along its path.
          std::uint32_t objs[kMaxObjects];
          Affine3f objectFromWorld[kMaxObjects];
          std::uint32_t triObj[kMaxTriangles], tris[kMaxTriangles];
          int nObj = 0, nTri = 0;
          // Adds triangle t of object o; @return the object's slot, -1 when they are full.
          const auto add = [&](std::uint32_t o, std::uint32_t t) {
            int oi = int(std::find(objs, objs + nObj, o) - objs);
            if (oi == nObj) {
              if (nObj == kMaxObjects) return -1;
              objs[nObj] = o;
              objectFromWorld[nObj] = boundaries_[o]->worldFromObject().inverse(Eigen::Isometry);
              ++nObj;
            }
            bool seen = false;
            for (int k = 0; k < nTri && !seen; ++k)
              seen = tris[k] == t && triObj[k] == std::uint32_t(oi);
            if (!seen && nTri < kMaxTriangles) {
              triObj[nTri] = std::uint32_t(oi);
              tris[nTri++] = t;
            }
            return oi;
          };
          for (std::uint32_t b : fb_.of(i)) add(bObject_[b], bTriangle_[b]);
          // Walls: each one's closest triangle at the start, and each wall object's closest
          // triangle at the end (a particle that slid along a tessellated wall may cross
          // the next triangle). A crossed triangle, or one within the minimum distance, is
          // within max(dmin, path length) of the end: the query needs no farther reach.
          bool endQueried[kMaxObjects] = {};
          const float endReach = std::max(dmin, (x[i] - xOld_[i]).norm());
          for (std::uint32_t k = wallOffsets_[i]; k < wallOffsets_[i + 1]; ++k) {
            const WallContact& w = walls_[k];
            const int oi = add(w.object, w.triangle);
            if (oi < 0 || endQueried[oi]) continue;
            endQueried[oi] = true;
            if (const auto q = boundaries_[w.object]->surface().closestWithin(
                    objectFromWorld[oi] * x[i], endReach))
              add(w.object, q->triangle);
          }
          if (nTri == 0) {
            const auto it =
                std::lower_bound(far.particles.begin(), far.particles.end(), std::uint32_t(i));
            if (it == far.particles.end() || *it != i) continue;  // far from every wall
            const std::size_t f = std::size_t(it - far.particles.begin());
            for (std::uint32_t k = far.offsets[f]; k < far.offsets[f + 1]; ++k)
              add(far.candidates[k].object, far.candidates[k].triangle);
          }
          bool moved = false;
          // A correction can put a particle near another wall (corners): a few passes.
          for (int pass = 0; pass < 3; ++pass) {
            // 1. Crossings: the first triangle the path x_old -> x_new passes through.
            float first = 2.f;
            int hit = -1;
            for (int k = 0; k < nTri; ++k) {
              const BoundaryObject& obj = *boundaries_[objs[triObj[k]]];
              const Affine3f& ofw = objectFromWorld[triObj[k]];
              const auto& tri = obj.mesh().triangles[tris[k]];
              const auto& vtx = obj.mesh().vertices;
              const float t = segmentCrossesTriangle(ofw * xOld_[i], ofw * x[i], vtx[tri[0]],
                                                     vtx[tri[1]], vtx[tri[2]]);
              if (t >= 0.f && t < first) first = t, hit = k;
            }
            Vec3f pushWorld;
            const BoundaryObject* wall = nullptr;
            if (hit >= 0) {
              wall = boundaries_[objs[triObj[hit]]].get();
              const Affine3f& ofw = objectFromWorld[triObj[hit]];
              const auto& tri = wall->mesh().triangles[tris[hit]];
              const Vec3f a = wall->mesh().vertices[tri[0]];
              Vec3f n = wall->mesh().faceNormal(tris[hit]);
              const Vec3f xo = ofw * xOld_[i], xn = ofw * x[i];
              if ((xo - a).dot(n) < 0.f) n = -n;  // towards the side the particle came from
              const float sOld = (xo - a).dot(n), sNew = (xn - a).dot(n);
              const Vec3f fixed = xn + (placement(sOld) - sNew) * n;
              x[i] = wall->worldFromObject() * fixed;
              pushWorld = (wall->worldFromObject().linear() * n).normalized();
            } else {
              // 2. Too close without crossing: back out along the surface's normal.
              float best = dmin;
              int bestObj = -1;
              SurfacePoint bestQ;
              for (int oi = 0; oi < nObj; ++oi) {
                const SurfacePoint q =
                    boundaries_[objs[oi]]->surface().closest(objectFromWorld[oi] * x[i]);
                if (q.distance < best) best = q.distance, bestObj = oi, bestQ = q;
              }
              if (bestObj < 0) break;
              wall = boundaries_[objs[bestObj]].get();
              const Affine3f& ofw = objectFromWorld[bestObj];
              const Vec3f xn = ofw * x[i], xo = ofw * xOld_[i];
              Vec3f push = bestQ.distance > 1e-7f ? Vec3f((xn - bestQ.point) / bestQ.distance)
                                                  : bestQ.normal;
              if (bestQ.distance <= 1e-7f && (xo - bestQ.point).dot(push) < 0.f) push = -push;
              x[i] = wall->worldFromObject() *
                     (bestQ.point + placement((xo - bestQ.point).norm()) * push);
              pushWorld = (wall->worldFromObject().linear() * push).normalized();
            }
            // Only the velocity into the wall goes; the tangential part is the flow's.
            const float vn = (v[i] - wall->velocityAt(x[i])).dot(pushWorld);
            if (vn < 0.f) v[i] -= vn * pushWorld;
            moved = true;
          }
          count += moved ? 1 : 0;
        }
        return count;
      },
      [](std::size_t a, std::size_t b) { return a + b; });
  stats_.correctedParticles = corrected;
}

}  // namespace il::sph
