// Closest-point queries on a 50,000-triangle mesh: SurfaceQuery (4-wide BVH) against the
// brute-force reference in the same run. Queries are in random order, the worst case for
// caches; callers that sort their queries along a space-filling curve do better.
//
// Query sets on the unit UV sphere (radius r = |q|):
//   near  r in [0.95, 1.05]  particles and sensor cells next to the surface;
//   shell r in [1, 1.5]      the interaction space around an object (0.5 radii margin);
//   box   uniform in the bounds + 0.5 margin, inside included. Queries near the centre of
//         a sphere are the worst case of any exact method: every triangle is within the
//         tessellation error of the nearest, so all of them must be looked at.
// And a random soup of 50,000 triangles in the unit cube, queries in the cube + 0.25.

#include <benchmark/benchmark.h>

#include <cmath>
#include <vector>

#include "il/core/closest_point.h"
#include "il/core/random.h"

namespace {

using il::Vec3f;

/// UV sphere of radius 1, `stacks` x `slices` quads split in two. The pole rows hold
/// degenerate triangles, which SurfaceQuery leaves out.
il::TriangleMesh uvSphere(int stacks, int slices) {
  il::TriangleMesh m;
  const double pi = 3.14159265358979323846;
  for (int i = 0; i <= stacks; ++i) {
    const double theta = pi * i / stacks;
    for (int j = 0; j < slices; ++j) {
      const double phi = 2.0 * pi * j / slices;
      m.vertices.emplace_back(static_cast<float>(std::sin(theta) * std::cos(phi)),
                              static_cast<float>(std::sin(theta) * std::sin(phi)),
                              static_cast<float>(std::cos(theta)));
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

il::TriangleMesh randomSoup(std::size_t count) {
  il::Rng rng(99);
  il::TriangleMesh m;
  const auto point = [&rng](double lo, double hi) {
    return Vec3f(static_cast<float>(rng.uniform(lo, hi)), static_cast<float>(rng.uniform(lo, hi)),
                 static_cast<float>(rng.uniform(lo, hi)));
  };
  for (std::size_t t = 0; t < count; ++t) {
    const Vec3f a = point(0, 1);
    const auto base = static_cast<std::uint32_t>(m.vertices.size());
    m.vertices.insert(m.vertices.end(), {a, a + point(-0.03, 0.03), a + point(-0.03, 0.03)});
    m.triangles.push_back({base, base + 1, base + 2});
  }
  return m;
}

const il::TriangleMesh& sphere() {
  static const il::TriangleMesh mesh = uvSphere(125, 200);  // 50,000 triangles
  return mesh;
}

const il::TriangleMesh& soup() {
  static const il::TriangleMesh mesh = randomSoup(50'000);
  return mesh;
}

enum QuerySet { kNear, kShell, kBox, kSoup };

std::vector<Vec3f> queries(QuerySet set, std::size_t n) {
  il::Rng rng(2024 + set);
  std::vector<Vec3f> out;
  out.reserve(n);
  while (out.size() < n) {
    if (set == kBox || set == kSoup) {
      const double lo = set == kBox ? -1.5 : -0.25;
      const double hi = set == kBox ? 1.5 : 1.25;
      out.emplace_back(static_cast<float>(rng.uniform(lo, hi)),
                       static_cast<float>(rng.uniform(lo, hi)),
                       static_cast<float>(rng.uniform(lo, hi)));
      continue;
    }
    const Vec3f d(static_cast<float>(rng.uniform(-1, 1)), static_cast<float>(rng.uniform(-1, 1)),
                  static_cast<float>(rng.uniform(-1, 1)));
    if (d.norm() > 1.f || d.norm() < 1e-3f) continue;  // uniform direction by rejection
    const double r = set == kNear ? rng.uniform(0.95, 1.05) : rng.uniform(1.0, 1.5);
    out.push_back(static_cast<float>(r) * d.normalized());
  }
  return out;
}

void BM_SurfaceQuery(benchmark::State& state) {
  const auto set = static_cast<QuerySet>(state.range(0));
  const il::TriangleMesh& mesh = set == kSoup ? soup() : sphere();
  const il::SurfaceQuery query(mesh);
  constexpr std::size_t kCount = 1 << 14;
  const std::vector<Vec3f> points = queries(set, kCount);
  std::size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(query.closest(points[i++ & (kCount - 1)]));
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()));
  state.SetLabel(set == kNear    ? "sphere near"
                 : set == kShell ? "sphere shell"
                 : set == kBox   ? "sphere box"
                                 : "soup");
}
BENCHMARK(BM_SurfaceQuery)->Arg(kNear)->Arg(kShell)->Arg(kBox)->Arg(kSoup);

void BM_ClosestPointBruteForce(benchmark::State& state) {
  const auto set = static_cast<QuerySet>(state.range(0));
  const il::TriangleMesh& mesh = set == kSoup ? soup() : sphere();
  const std::vector<Vec3f> points = queries(set, 64);
  std::size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(il::closestPointBruteForce(mesh, points[i++ & 63]));
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()));
  state.SetLabel(set == kShell ? "sphere shell" : "soup");
}
BENCHMARK(BM_ClosestPointBruteForce)->Arg(kShell)->Arg(kSoup)->Unit(benchmark::kMicrosecond);

void BM_SurfaceQueryBuild(benchmark::State& state) {
  for (auto _ : state) {
    const il::SurfaceQuery query(sphere());
    benchmark::DoNotOptimize(query.triangleCount());
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations() * sphere().triangleCount()));
}
BENCHMARK(BM_SurfaceQueryBuild)->Unit(benchmark::kMillisecond);

}  // namespace
