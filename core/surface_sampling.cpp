#include "il/core/surface_sampling.h"

#include <algorithm>
#include <cmath>

#include "il/core/error.h"

namespace il {

Vec3f SurfaceSample::position(const TriangleMesh& mesh) const {
  const auto& t = mesh.triangles[triangle];
  return wa * mesh.vertices[t[0]] + wb * mesh.vertices[t[1]] + wc * mesh.vertices[t[2]];
}

AreaSampler::AreaSampler(const TriangleMesh& mesh) {
  cdf_.resize(mesh.triangleCount());
  double sum = 0.0;
  for (std::size_t t = 0; t < cdf_.size(); ++t) {
    sum += mesh.triangleArea(t);
    cdf_[t] = sum;
  }
  total_ = sum;
  if (!(total_ > 0.0)) throw DataError("surface sampling: mesh has zero total area");
}

SurfaceSample AreaSampler::sample(Rng& rng) const {
  // upper_bound on the cumulative areas skips zero-area triangles automatically.
  const double target = rng.uniform() * total_;
  auto it = std::upper_bound(cdf_.begin(), cdf_.end(), target);
  if (it == cdf_.end()) --it;
  const double r1 = std::sqrt(rng.uniform());
  const double r2 = rng.uniform();
  SurfaceSample s;
  s.triangle = static_cast<std::uint32_t>(it - cdf_.begin());
  s.wa = static_cast<float>(1.0 - r1);
  s.wb = static_cast<float>(r1 * (1.0 - r2));
  s.wc = static_cast<float>(r1 * r2);
  return s;
}

std::vector<SurfaceSample> sampleSurface(const TriangleMesh& mesh, std::size_t count,
                                         std::uint64_t seed) {
  AreaSampler sampler(mesh);
  Rng rng(seed);
  std::vector<SurfaceSample> out(count);
  for (auto& s : out) s = sampler.sample(rng);
  return out;
}

}  // namespace il
