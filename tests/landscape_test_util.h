#pragma once
// Shared fixtures for landscape tests: synthetic flows sampled at cell centres, random
// signatures and hand-written distance matrices.

#include <cstdint>
#include <functional>
#include <initializer_list>
#include <tuple>
#include <vector>

#include "il/analysis/distance_matrix.h"
#include "il/core/particle_view.h"
#include "il/core/random.h"
#include "il/landscape/recorder.h"
#include "il/landscape/sensor_field.h"
#include "il/landscape/signature.h"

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

/// @brief A signature with default settings except `bins` and `time_spans`, whose every span
/// holds random unit-sum histograms (seeded, so tests are reproducible). Spans are drawn
/// independently, not as true prefixes: distance code must not assume they nest.
inline landscape::Signature randomSignature(std::uint64_t seed, int bins = 8, int spans = 2) {
  Rng rng(seed);
  landscape::Signature s;
  s.settings.bins = bins;
  s.settings.time_spans = spans;
  s.spans.resize(spans);
  for (auto& span : s.spans) {
    span.active_sensors = 3;  // any non-zero count: the span is not empty
    for (auto& h : span.histograms) {
      h.resize(bins);
      double sum = 0;
      for (auto& v : h) sum += v = rng.uniform();
      for (auto& v : h) v /= sum;
    }
  }
  return s;
}

/// A symmetric n x n distance matrix, zero on the diagonal and at every pair not listed;
/// each (i, j, d) sets both d(i, j) and d(j, i).
inline analysis::DistanceMatrix symmetricDistances(
    std::size_t n, std::initializer_list<std::tuple<std::size_t, std::size_t, double>> pairs) {
  analysis::DistanceMatrix d(n);
  for (const auto& [i, j, v] : pairs) d(i, j) = d(j, i) = v;
  return d;
}

}  // namespace il::testing
