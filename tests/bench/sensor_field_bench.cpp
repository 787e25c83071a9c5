// Sensor placement and point -> sensor lookup, each against its naive reference in the
// same run: VDB lookup vs scanning every sensor box (the paper's O(mn)), hashed
// Poisson-disk dart throwing vs testing every kept sample.

#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <vector>

#include "il/core/random.h"
#include "il/landscape/poisson_disk.h"
#include "il/landscape/sensor_field.h"

namespace il::landscape {
namespace {

/// Torus of major radius 1 and minor radius 0.4 (about 2.8 x 2.8 x 0.8 units) with
/// 250 x 100 quads = 50k triangles.
TriangleMesh makeTorus(int major = 250, int minor = 100) {
  TriangleMesh mesh;
  for (int i = 0; i < major; ++i) {
    const double u = 2.0 * std::numbers::pi * i / major;
    for (int j = 0; j < minor; ++j) {
      const double v = 2.0 * std::numbers::pi * j / minor;
      const double r = 1.0 + 0.4 * std::cos(v);
      mesh.vertices.emplace_back(float(r * std::cos(u)), float(r * std::sin(u)),
                                 float(0.4 * std::sin(v)));
    }
  }
  auto at = [&](int i, int j) { return std::uint32_t((i % major) * minor + (j % minor)); };
  for (int i = 0; i < major; ++i) {
    for (int j = 0; j < minor; ++j) {
      mesh.triangles.push_back({at(i, j), at(i + 1, j), at(i + 1, j + 1)});
      mesh.triangles.push_back({at(i, j), at(i + 1, j + 1), at(i, j + 1)});
    }
  }
  return mesh;
}

struct Fixture {
  TriangleMesh torus = makeTorus();
  InteractionSpace space = InteractionSpace::around(torus.bounds(), 1.5f);
  SensorSettings settings;  // c = 0.1, max depth 8, 30 darts per sample
  SensorField field = SensorField::build(torus, space, settings, 1);
};

const Fixture& fixture() {
  static const Fixture f;
  return f;
}

std::vector<Vec3f> randomPointsIn(const Aabb& box, std::size_t count, std::uint64_t seed) {
  Rng rng(seed);
  std::vector<Vec3f> points(count);
  for (Vec3f& p : points) {
    for (int a = 0; a < 3; ++a) p[a] = float(rng.uniform(box.min()[a], box.max()[a]));
  }
  return points;
}

void addFieldCounters(benchmark::State& state, const SensorField& field) {
  state.counters["sensors"] = double(field.sensors().size());
  state.counters["samples"] = double(field.surfaceSamples().size());
}

/// Times batched lookups of `points` and records the throughput.
void timeFindAll(benchmark::State& state, const SensorField& field,
                 const std::vector<Vec3f>& points) {
  std::vector<std::int32_t> out(points.size());
  for (auto _ : state) {
    field.findAll(points, out);
    benchmark::DoNotOptimize(out.data());
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(state.iterations() * std::int64_t(points.size()));
  addFieldCounters(state, field);
}

/// Batched VDB lookup, TBB over all cores: the tracking path.
void BM_FindAll_Vdb(benchmark::State& state) {
  const Fixture& f = fixture();
  const auto points = randomPointsIn(f.space.box, std::size_t(state.range(0)), 2);
  timeFindAll(state, f.field, points);
}
BENCHMARK(BM_FindAll_Vdb)->Arg(1 << 20)->Unit(benchmark::kMillisecond)->UseRealTime();

/// Same, with points sorted into 1/64-of-U bricks in z-y-x order: the coherent access of a
/// solver that keeps particles sorted along a space-filling curve.
void BM_FindAll_Vdb_Coherent(benchmark::State& state) {
  const Fixture& f = fixture();
  auto points = randomPointsIn(f.space.box, std::size_t(state.range(0)), 2);
  const Aabb& u = f.space.box;
  auto brick = [&](const Vec3f& p) {
    const Vec3i b = ((p - u.min()).cwiseQuotient(u.sizes()) * 64.f).cast<int>();
    return (b.z() * 64 + b.y()) * 64 + b.x();
  };
  std::sort(points.begin(), points.end(),
            [&](const Vec3f& a, const Vec3f& b) { return brick(a) < brick(b); });
  timeFindAll(state, f.field, points);
}
BENCHMARK(BM_FindAll_Vdb_Coherent)->Arg(1 << 20)->Unit(benchmark::kMillisecond)->UseRealTime();

/// Single-point VDB lookup on one thread (an accessor per call).
void BM_Find_Vdb_OneThread(benchmark::State& state) {
  const Fixture& f = fixture();
  const auto points = randomPointsIn(f.space.box, std::size_t(state.range(0)), 2);
  for (auto _ : state) {
    std::int64_t sum = 0;
    for (const Vec3f& p : points) sum += f.field.find(p);
    benchmark::DoNotOptimize(sum);
  }
  state.SetItemsProcessed(state.iterations() * std::int64_t(points.size()));
  addFieldCounters(state, f.field);
}
BENCHMARK(BM_Find_Vdb_OneThread)->Arg(1 << 20)->Unit(benchmark::kMillisecond);

/// Reference: scan every sensor box, one thread (fewer points: it is ~1000x slower).
void BM_Find_BruteForce_OneThread(benchmark::State& state) {
  const Fixture& f = fixture();
  const auto points = randomPointsIn(f.space.box, std::size_t(state.range(0)), 2);
  for (auto _ : state) {
    std::int64_t sum = 0;
    for (const Vec3f& p : points) sum += f.field.findBruteForce(p);
    benchmark::DoNotOptimize(sum);
  }
  state.SetItemsProcessed(state.iterations() * std::int64_t(points.size()));
  addFieldCounters(state, f.field);
}
BENCHMARK(BM_Find_BruteForce_OneThread)->Arg(20000)->Unit(benchmark::kMillisecond);

/// Sample distance from the benchmark argument, given in thousandths of a unit.
SensorSettings settingsFor(const benchmark::State& state) {
  SensorSettings settings;
  settings.sample_distance = float(state.range(0)) / 1000.f;
  return settings;
}

/// Full sensor build: hashed Poisson-disk sampling + octree + VDB index (items = triangles).
void BM_Build_Hashed(benchmark::State& state) {
  const Fixture& f = fixture();
  const SensorSettings settings = settingsFor(state);
  std::size_t sensors = 0, samples = 0;
  for (auto _ : state) {
    SensorField field = SensorField::build(f.torus, f.space, settings, 1);
    sensors = field.sensors().size();
    samples = field.surfaceSamples().size();
    benchmark::DoNotOptimize(field.sensors().data());
  }
  state.SetItemsProcessed(state.iterations() * std::int64_t(f.torus.triangleCount()));
  state.counters["sensors"] = double(sensors);
  state.counters["samples"] = double(samples);
}
BENCHMARK(BM_Build_Hashed)->Arg(100)->Arg(50)->Unit(benchmark::kMillisecond);

/// Reference build: O(n^2) Poisson-disk test against every kept sample, same octree.
void BM_Build_BruteForcePoisson(benchmark::State& state) {
  const Fixture& f = fixture();
  const SensorSettings settings = settingsFor(state);
  std::size_t sensors = 0, samples = 0;
  for (auto _ : state) {
    SensorField field =
        SensorField::fromSamples(poissonDiskSamplesBruteForce(f.torus, settings.sample_distance,
                                                              settings.darts_per_sample, 1),
                                 f.space, settings.max_depth);
    sensors = field.sensors().size();
    samples = field.surfaceSamples().size();
    benchmark::DoNotOptimize(field.sensors().data());
  }
  state.SetItemsProcessed(state.iterations() * std::int64_t(f.torus.triangleCount()));
  state.counters["sensors"] = double(sensors);
  state.counters["samples"] = double(samples);
}
BENCHMARK(BM_Build_BruteForcePoisson)->Arg(100)->Arg(50)->Unit(benchmark::kMillisecond);

/// Breakdown of the build: Poisson-disk sampling alone.
void BM_Poisson_Hashed(benchmark::State& state) {
  const Fixture& f = fixture();
  for (auto _ : state) {
    auto samples =
        poissonDiskSamples(f.torus, f.settings.sample_distance, f.settings.darts_per_sample, 1);
    benchmark::DoNotOptimize(samples.data());
  }
  addFieldCounters(state, f.field);
}
BENCHMARK(BM_Poisson_Hashed)->Unit(benchmark::kMillisecond);

/// Breakdown of the build: octree + VDB index from given samples.
void BM_OctreeAndIndex(benchmark::State& state) {
  const Fixture& f = fixture();
  for (auto _ : state) {
    SensorField field =
        SensorField::fromSamples(f.field.surfaceSamples(), f.space, f.settings.max_depth);
    benchmark::DoNotOptimize(field.sensors().data());
  }
  addFieldCounters(state, f.field);
}
BENCHMARK(BM_OctreeAndIndex)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace il::landscape
