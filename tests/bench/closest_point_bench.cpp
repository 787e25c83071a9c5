// Closest-point queries: the BVH against the brute-force reference, in the same run, on a
// ~50k-triangle mesh (icosphere, 5 subdivisions = 20480 triangles, is too small; 6 levels
// give 81920; we take a lat-long sphere with 50,000 triangles to hit the target size).

#include <benchmark/benchmark.h>

#include <cmath>
#include <vector>

#include "core/closest_point.h"
#include "core/random.h"

namespace {

using il::Vec3f;

/// UV sphere of radius 1 with `stacks` x `slices` quads split in two (poles degenerate
/// triangles are kept: the BVH must skip them).
il::TriangleMesh uvSphere(int stacks, int slices) {
  il::TriangleMesh m;
  const float pi = 3.14159265358979f;
  for (int i = 0; i <= stacks; ++i) {
    const float theta = pi * static_cast<float>(i) / static_cast<float>(stacks);
    for (int j = 0; j < slices; ++j) {
      const float phi = 2.f * pi * static_cast<float>(j) / static_cast<float>(slices);
      m.vertices.emplace_back(std::sin(theta) * std::cos(phi), std::sin(theta) * std::sin(phi),
                              std::cos(theta));
    }
  }
  const auto at = [slices](int i, int j) {
    return static_cast<std::uint32_t>(i * slices + (j % slices));
  };
  for (int i = 0; i < stacks; ++i) {
    for (int j = 0; j < slices; ++j) {
      m.triangles.push_back({at(i, j), at(i + 1, j), at(i + 1, j + 1)});
      m.triangles.push_back({at(i, j), at(i + 1, j + 1), at(i, j + 1)});
    }
  }
  return m;
}

const il::TriangleMesh& mesh() {
  static const il::TriangleMesh sphere = uvSphere(125, 200);  // 50,000 triangles
  return sphere;
}

std::vector<Vec3f> queries(std::size_t n) {
  il::Rng rng(2024);
  std::vector<Vec3f> q(n);
  for (Vec3f& p : q) {
    p = Vec3f(static_cast<float>(rng.uniform(-1.5, 1.5)),
              static_cast<float>(rng.uniform(-1.5, 1.5)),
              static_cast<float>(rng.uniform(-1.5, 1.5)));
  }
  return q;
}

void BM_SurfaceQueryBvh(benchmark::State& state) {
  const il::SurfaceQuery query(mesh());
  const std::vector<Vec3f> points = queries(4096);
  std::size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(query.closest(points[i++ & 4095]));
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()));
  state.counters["triangles"] = static_cast<double>(query.triangleCount());
}
BENCHMARK(BM_SurfaceQueryBvh);

void BM_SurfaceQueryBuild(benchmark::State& state) {
  for (auto _ : state) {
    il::SurfaceQuery query(mesh());
    benchmark::DoNotOptimize(query.triangleCount());
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations() * mesh().triangleCount()));
}
BENCHMARK(BM_SurfaceQueryBuild)->Unit(benchmark::kMillisecond);

void BM_ClosestPointBruteForce(benchmark::State& state) {
  const std::vector<Vec3f> points = queries(64);
  std::size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(il::closestPointBruteForce(mesh(), points[i++ & 63]));
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()));
}
BENCHMARK(BM_ClosestPointBruteForce)->Unit(benchmark::kMicrosecond);

}  // namespace
