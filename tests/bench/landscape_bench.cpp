// Tracking and encoding throughput, each beside its naive reference in the same run:
// - tracking: VDB-indexed Recorder vs a linear scan over all sensors (the paper's O(mn));
// - encoding: the encoder vs a straightforward map-based implementation of the same math.
#include <benchmark/benchmark.h>

#include <map>
#include <tuple>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include "il/core/random.h"
#include "il/landscape/encoder.h"
#include "il/landscape/vector_field.h"
#include "il/scenes/procedural.h"

namespace {

using namespace il;
using namespace il::landscape;

/// The default scene's object: a chair scaled x3 in a 1.5 m margin, c = 0.1, depth 8.
struct World {
  TriangleMesh object = [] {
    TriangleMesh m = scenes::makeChair();
    m.transform(Affine3f(Eigen::Scaling(3.f)));
    return m;
  }();
  InteractionSpace space = InteractionSpace::around(object.bounds(), 1.5f);
  SensorField field = SensorField::build(object, space, SensorSettings{}, 1);
  SurfaceQuery surface{object};

  static const World& get() {
    static const World w;
    return w;
  }
  std::vector<Vec3f> randomPoints(std::size_t n, std::uint64_t seed) const {
    Rng rng(seed);
    std::vector<Vec3f> p(n);
    for (auto& x : p) {
      x = Vec3f(rng.uniform(space.box.min().x(), space.box.max().x()),
                rng.uniform(space.box.min().y(), space.box.max().y()),
                rng.uniform(space.box.min().z(), space.box.max().z()));
    }
    return p;
  }
};

void BM_TrackingVdb(benchmark::State& state) {
  const World& w = World::get();
  const std::size_t n = 1'000'000;
  const std::vector<Vec3f> x = w.randomPoints(n, 2);
  const std::vector<Vec3f> v(n, Vec3f(1, 0, 0));
  std::vector<ParticleId> ids(n);
  for (std::size_t i = 0; i < n; ++i) ids[i] = i;
  for (auto _ : state) {
    Recorder recorder(w.field, {.max_samples = n});
    recorder.record(0.0, {ids, x, v});
    benchmark::DoNotOptimize(recorder.samples().data());
  }
  state.SetItemsProcessed(state.iterations() * n);
  state.counters["sensors"] = static_cast<double>(w.field.sensors().size());
}

void BM_TrackingLinearScan(benchmark::State& state) {
  const World& w = World::get();
  const std::size_t n = 20'000;
  const std::vector<Vec3f> x = w.randomPoints(n, 2);
  std::vector<std::int32_t> out(n);
  for (auto _ : state) {
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n), [&](const auto& r) {
      for (std::size_t i = r.begin(); i < r.end(); ++i) out[i] = w.field.findBruteForce(x[i]);
    });
    benchmark::DoNotOptimize(out.data());
  }
  state.SetItemsProcessed(state.iterations() * n);
}

/// About 1 M samples: 5,000 particles swirling around the chair for 200 frames.
const Recorder& millionSamples() {
  static const Recorder recorder = [] {
    const World& w = World::get();
    Recorder r(w.field, {.max_samples = 2'000'000});
    Rng rng(4);
    std::vector<ParticleId> ids(6500);
    std::vector<Vec3f> x = w.randomPoints(ids.size(), 5), v(ids.size());
    for (std::size_t i = 0; i < ids.size(); ++i) ids[i] = i;
    for (int f = 0; f < 200; ++f) {
      for (std::size_t i = 0; i < x.size(); ++i) {
        v[i] = Vec3f(-x[i].y(), x[i].x(), -0.2f) + 0.2f * Vec3f(rng.uniform(-1, 1), 0, 0);
        x[i] += 0.025f * v[i];
      }
      r.record(0.025 * f, {ids, x, v});
    }
    return r;
  }();
  return recorder;
}

void BM_Encode(benchmark::State& state) {
  const Recorder& r = millionSamples();
  EncoderSettings settings;
  settings.time_spans = static_cast<int>(state.range(0));
  for (auto _ : state) {
    benchmark::DoNotOptimize(
        encode(r, World::get().surface, settings, {"test", "", 0}).signature.spans.data());
  }
  state.SetItemsProcessed(state.iterations() * r.samples().size());
  state.counters["samples"] = static_cast<double>(r.samples().size());
}

/// Naive reference: the same math with a std::map keyed by (sensor, cell), neighbours found
/// by map lookups, one closest-point query per cell, single-threaded, full capture only.
void BM_EncodeNaiveMap(benchmark::State& state) {
  const Recorder& r = millionSamples();
  const auto& sensors = r.field().sensors();
  const int res = 8, bins = 16;
  EncoderSettings settings;
  for (auto _ : state) {
    std::map<std::tuple<int, int, int, int>, std::pair<Vec3d, int>> cells;
    for (const auto& s : r.samples()) {
      const Sensor& sensor = sensors[s.sensor];
      const Vec3i ijk = ((s.position - sensor.box.min()).cwiseQuotient(sensor.extent() / res))
                            .cast<int>()
                            .cwiseMax(0)
                            .cwiseMin(res - 1);
      auto& c = cells[{s.sensor, ijk.x(), ijk.y(), ijk.z()}];
      c.first += s.velocity.cast<double>();
      ++c.second;
    }
    std::vector<double> hist(kAttributeCount * bins, 0.0);
    auto vectorAt = [&](int s, int i, int j, int k, Vec3f& u) {
      auto it = cells.find({s, i, j, k});
      if (it == cells.end()) return false;
      u = (it->second.first / it->second.second).cast<float>();
      return true;
    };
    for (const auto& [key, acc] : cells) {
      const auto [s, i, j, k] = key;
      const Sensor& sensor = sensors[s];
      const float rsize = sensor.size();
      const Vec3f h = sensor.extent() / res / rsize;
      Vec3f u = Vec3f::Zero();
      vectorAt(s, i, j, k, u);
      Mat3f t = Mat3f::Zero();
      for (int axis = 0; axis < 3; ++axis) {
        int lo[3] = {i, j, k}, hi[3] = {i, j, k};
        --lo[axis];
        ++hi[axis];
        Vec3f ul = Vec3f::Zero(), uh = Vec3f::Zero();
        const bool hasLo = lo[axis] >= 0 && vectorAt(s, lo[0], lo[1], lo[2], ul);
        const bool hasHi = hi[axis] < res && vectorAt(s, hi[0], hi[1], hi[2], uh);
        if (hasLo && hasHi)
          t.col(axis) = (uh - ul) / (2 * h[axis]);
        else if (hasHi)
          t.col(axis) = (uh - u) / h[axis];
        else if (hasLo)
          t.col(axis) = (u - ul) / h[axis];
      }
      const Vec3f centre =
          sensor.box.min() +
          (sensor.extent() / res).cwiseProduct(Vec3f(i + 0.5f, j + 0.5f, k + 0.5f));
      const SurfacePoint sp = World::get().surface.closest(centre);
      const double w = sensor.extent().prod() * std::exp(-std::pow(sp.distance / rsize, 2));
      const FlowAttributes fa = flowAttributes(t);
      const float speed = u.norm();
      const float values[6] = {fa.tensor, fa.dilatation,
                               fa.shear,  fa.vorticity,
                               speed,     speed > 0 ? u.dot(sp.normal) / speed : 0.f};
      for (int a = 0; a < kAttributeCount; ++a) {
        const float m = mapAttribute(Attribute(a), values[a], settings);
        hist[a * bins + std::min(static_cast<int>(m * bins), bins - 1)] += w;
      }
    }
    benchmark::DoNotOptimize(hist.data());
  }
  state.SetItemsProcessed(state.iterations() * r.samples().size());
}

BENCHMARK(BM_TrackingVdb)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_TrackingLinearScan)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_Encode)->Arg(1)->Arg(8)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_EncodeNaiveMap)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace
