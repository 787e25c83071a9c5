#pragma once
// Shared fixtures for landscape tests: synthetic flows sampled at cell centres.

#include <functional>
#include <vector>

#include "core/particle_view.h"
#include "landscape/recorder.h"
#include "landscape/sensor_field.h"

namespace il::testing {

/// Particle arrays that a test fills and views.
struct Particles {
  std::vector<ParticleId> ids;
  std::vector<Vec3f> x, v;
  ParticleView view() const { return {ids, x, v}; }
  void add(ParticleId id, const Vec3f& p, const Vec3f& u) {
    ids.push_back(id);
    x.push_back(p);
    v.push_back(u);
  }
};

/// One particle at the centre of every cell of a res^3 grid over `box`, moving with flow(x).
inline Particles gridParticles(const Aabb& box, int res,
                               const std::function<Vec3f(const Vec3f&)>& flow) {
  Particles p;
  const Vec3f cell = box.sizes() / static_cast<float>(res);
  ParticleId id = 0;
  for (int k = 0; k < res; ++k)
    for (int j = 0; j < res; ++j)
      for (int i = 0; i < res; ++i) {
        const Vec3f x = box.min() + cell.cwiseProduct(Vec3f(i + 0.5f, j + 0.5f, k + 0.5f));
        p.add(id++, x, flow(x));
      }
  return p;
}

}  // namespace il::testing
