#include "il/sph/fluid_fill.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <vector>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include "il/core/error.h"
#include "il/sph/memory_budget.h"
#include "il/sph/solver.h"

namespace il::sph {

double windingNumber(const TriangleMesh& mesh, const Vec3f& p) {
  // Van Oosterom & Strackee's solid angle of each triangle seen from p, summed.
  double sum = 0;
  for (const auto& t : mesh.triangles) {
    const Eigen::Vector3d a = (mesh.vertices[t[0]] - p).cast<double>();
    const Eigen::Vector3d b = (mesh.vertices[t[1]] - p).cast<double>();
    const Eigen::Vector3d c = (mesh.vertices[t[2]] - p).cast<double>();
    const double la = a.norm(), lb = b.norm(), lc = c.norm();
    const double num = a.dot(b.cross(c));
    const double den = la * lb * lc + a.dot(b) * lc + b.dot(c) * la + c.dot(a) * lb;
    sum += 2.0 * std::atan2(num, den);
  }
  return sum / (4.0 * std::numbers::pi);
}

std::size_t addFluidBlockAvoidingBoundaries(Solver& solver, const Aabb& box, const Vec3f& velocity,
                                            float clearance, std::span<const std::uint8_t> solid) {
  if (box.isEmpty() || !box.min().allFinite() || !box.max().allFinite())
    throw ConfigError("addFluidBlockAvoidingBoundaries: the box is empty or not finite");
  const float r = float(solver.settings().particle_radius), d = 2.f * r;
  const Vec3d dims = latticeDimensions(box, r);
  const double siteCount = dims.prod();
  if (!(siteCount > 0)) return 0;
  // Checked before anything is allocated; it also bounds every axis's count to a size_t.
  requireMemory(solver.settings(),
                estimateMemory(solver.settings(), double(solver.particleCount()) + siteCount,
                               double(solver.boundaryPositions().size())),
                "a fluid block of " + formatCount(siteCount) + " lattice sites", false);
  const Eigen::Matrix<std::size_t, 3, 1> n = dims.cast<std::size_t>();
  const std::size_t count = n.x() * n.y() * n.z();
  std::vector<std::uint8_t> keep(count, 1);
  std::vector<Vec3f> sites(count);
  for (std::size_t c = 0; c < count; ++c) {
    const std::size_t x = c % n.x(), y = (c / n.x()) % n.y(), z = c / (n.x() * n.y());
    sites[c] = box.min() + Vec3f(r + float(x) * d, r + float(y) * d, r + float(z) * d);
  }
  for (std::size_t b = 0; b < solver.boundaryCount(); ++b) {
    const BoundaryObject& obj = solver.boundary(b);
    const bool isSolid = b >= solid.size() || solid[b] != 0;
    // No site closer than the boundary rest distance (see SolverSettings), hollow or solid.
    const float keepOut =
        std::max(clearance, float(solver.settings().boundary_rest_distance_factor) * r);
    const Affine3f objectFromWorld = obj.worldFromObject().inverse(Eigen::Isometry);
    Aabb near = obj.mesh().bounds();
    near.min().array() -= keepOut;
    near.max().array() += keepOut;
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, count),
                      [&](const tbb::blocked_range<std::size_t>& range) {
                        for (std::size_t c = range.begin(); c != range.end(); ++c) {
                          if (!keep[c]) continue;
                          const Vec3f p = objectFromWorld * sites[c];
                          if (!near.contains(p)) continue;
                          if (obj.surface().closest(p).distance < keepOut ||
                              (isSolid && std::abs(windingNumber(obj.mesh(), p)) > 0.5))
                            keep[c] = 0;
                        }
                      });
  }
  std::size_t added = 0;
  for (std::size_t c = 0; c < count; ++c) {
    if (!keep[c]) continue;
    solver.addParticle(sites[c], velocity);
    ++added;
  }
  return added;
}

}  // namespace il::sph
