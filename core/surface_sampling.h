#pragma once
/// @file
/// @brief Area-weighted random points on a triangle mesh.

#include <cstdint>
#include <vector>

#include "il/core/mesh.h"
#include "il/core/random.h"

namespace il {

/// A point on a mesh as triangle index plus barycentric weights of its corners.
struct SurfaceSample {
  std::uint32_t triangle = 0;
  float wa = 1.f, wb = 0.f, wc = 0.f;  ///< weights of corners a, b, c; sum to 1

  Vec3f position(const TriangleMesh& mesh) const;
};

/// @brief Draws triangles with probability proportional to area, and points uniformly in
/// them by the formula of Osada et al. 2002 (the paper's Poisson-disk candidate):
/// e = (1-sqrt(r1)) a + sqrt(r1)(1-r2) b + sqrt(r1) r2 c.
class AreaSampler {
 public:
  /// @throw DataError when the mesh has zero total area.
  explicit AreaSampler(const TriangleMesh& mesh);
  SurfaceSample sample(Rng& rng) const;
  double totalArea() const { return total_; }

 private:
  std::vector<double> cdf_;  // cumulative triangle areas
  double total_ = 0;
};

/// `count` area-weighted samples drawn with a fresh Rng(seed).
std::vector<SurfaceSample> sampleSurface(const TriangleMesh& mesh, std::size_t count,
                                         std::uint64_t seed);

}  // namespace il
