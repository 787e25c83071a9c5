// SPH benchmarks: neighbour-grid rebuild against an std::unordered_map hash-grid and a
// brute-force reference, and DFSPH on SPlisHSPlasH's dam-break scene. References run in
// the same binary so that the figures compare as ratios.
#include <benchmark/benchmark.h>

#include <cmath>
#include <unordered_map>

#include <tbb/global_control.h>

#include "il/core/error.h"
#include "il/core/random.h"
#include "il/sph/dfsph_pair_sums.h"
#include "il/sph/neighbor_grid.h"
#include "il/sph/solver.h"
#include "peer_dam_break.h"

namespace {

using il::Vec3f;
using namespace il::sph;

constexpr float kRadius = 0.0125f, kSupport = 4 * kRadius;

// A jittered lattice at the fluid's rest spacing 2r: the neighbour counts of a real step.
std::vector<Vec3f> fluidLikePoints(std::size_t n) {
  const int side = int(std::ceil(std::cbrt(double(n))));
  il::Rng rng(42);
  std::vector<Vec3f> p;
  p.reserve(n);
  for (int z = 0; z < side && p.size() < n; ++z)
    for (int y = 0; y < side && p.size() < n; ++y)
      for (int x = 0; x < side && p.size() < n; ++x)
        p.push_back(Vec3f(float(x), float(y), float(z)) * (2 * kRadius) +
                    Vec3f(float(rng.uniform(-0.2, 0.2)), float(rng.uniform(-0.2, 0.2)),
                          float(rng.uniform(-0.2, 0.2))) *
                        kRadius);
  return p;
}

void BM_NeighborGridRebuild(benchmark::State& state) {
  const auto pts = fluidLikePoints(std::size_t(state.range(0)));
  NeighborGrid grid;
  NeighborLists nl;
  for (auto _ : state) {
    grid.build(pts, kSupport);
    grid.query(pts, kSupport, nl, true);
    benchmark::DoNotOptimize(nl.indices.data());
  }
  state.SetItemsProcessed(state.iterations() * std::int64_t(pts.size()));
  state.counters["neighbors_per_particle"] = double(nl.pairCount()) / double(pts.size());
}
BENCHMARK(BM_NeighborGridRebuild)
    ->Arg(59319)
    ->Arg(250047)
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond);

// Reference: the textbook hash grid (std::unordered_map of cell -> point list), serial.
void BM_HashGridReference(benchmark::State& state) {
  const auto pts = fluidLikePoints(std::size_t(state.range(0)));
  NeighborLists nl;
  auto key = [](int x, int y, int z) {
    return (std::uint64_t(std::uint32_t(x) & 0x1fffff)) |
           (std::uint64_t(std::uint32_t(y) & 0x1fffff) << 21) |
           (std::uint64_t(std::uint32_t(z) & 0x1fffff) << 42);
  };
  const float inv = 1.f / kSupport, r2 = kSupport * kSupport;
  for (auto _ : state) {
    std::unordered_map<std::uint64_t, std::vector<std::uint32_t>> cells;
    for (std::size_t i = 0; i < pts.size(); ++i) {
      const Eigen::Vector3i c = (pts[i] * inv).array().floor().cast<int>();
      cells[key(c.x(), c.y(), c.z())].push_back(std::uint32_t(i));
    }
    nl.offsets.assign(pts.size() + 1, 0);
    nl.indices.clear();
    for (std::size_t i = 0; i < pts.size(); ++i) {
      const Eigen::Vector3i c = (pts[i] * inv).array().floor().cast<int>();
      for (int dz = -1; dz <= 1; ++dz)
        for (int dy = -1; dy <= 1; ++dy)
          for (int dx = -1; dx <= 1; ++dx) {
            const auto it = cells.find(key(c.x() + dx, c.y() + dy, c.z() + dz));
            if (it == cells.end()) continue;
            for (std::uint32_t j : it->second)
              if (j != i && (pts[i] - pts[j]).squaredNorm() < r2) nl.indices.push_back(j);
          }
      nl.offsets[i + 1] = std::uint32_t(nl.indices.size());
    }
    benchmark::DoNotOptimize(nl.indices.data());
  }
  state.SetItemsProcessed(state.iterations() * std::int64_t(pts.size()));
}
BENCHMARK(BM_HashGridReference)
    ->Arg(59319)
    ->Arg(250047)
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond);

void BM_BruteForceReference(benchmark::State& state) {
  const auto pts = fluidLikePoints(std::size_t(state.range(0)));
  for (auto _ : state) {
    NeighborLists nl = bruteForceNeighbors(pts, pts, kSupport, true);
    benchmark::DoNotOptimize(nl.indices.data());
  }
  state.SetItemsProcessed(state.iterations() * std::int64_t(pts.size()));
}
BENCHMARK(BM_BruteForceReference)->Arg(4096)->UseRealTime()->Unit(benchmark::kMillisecond);

// The DFSPH iterations' two pair sums over the neighbour lists of a fluid-like lattice of
// 59,319 particles, portable loops against the AVX2 ones (argument 1; the same bits). One
// thread: the figure is the sums' own cost per pair.
void BM_DfsphPairSums(benchmark::State& state) {
  using namespace il::sph::detail;
  const auto pts = fluidLikePoints(59319);
  NeighborGrid grid;
  NeighborLists nl;
  grid.build(pts, kSupport);
  grid.query(pts, kSupport, nl, true);
  const std::size_t n = pts.size();
  il::Rng rng(7);
  std::vector<Vec4f> x(n), v(n);
  std::vector<float> vol(n, 1.6e-5f), k(n), gs(nl.pairCount());
  for (std::size_t i = 0; i < n; ++i) {
    x[i] = Vec4f(pts[i].x(), pts[i].y(), pts[i].z(), 0.f);
    v[i] =
        Vec4f(float(rng.uniform(-1, 1)), float(rng.uniform(-1, 1)), float(rng.uniform(-1, 1)), 0.f);
    k[i] = float(rng.uniform(0, 1e-4));
  }
  for (float& g : gs) g = float(rng.uniform(-1e5, 0));
  const DfsphPairArrays a{nl.indices.data(), gs.data(), vol.data(), x.data(), v.data()};
  const bool simd = state.range(0) != 0;
#if !IL_DFSPH_AVX2
  if (simd) {
    state.SkipWithError("built without AVX2");
    return;
  }
#endif
  std::vector<Vec4f> out(n);
  for (auto _ : state) {
    for (std::size_t i = 0; i < n; ++i) {
      const std::uint32_t b = nl.offsets[i], e = nl.offsets[i + 1];
#if IL_DFSPH_AVX2
      if (simd) {
        out[i] = densityRateSumAvx2(a, b, e, x[i], v[i]) +
                 stiffnessSumAvx2(a, k.data(), b, e, x[i], k[i]);
        continue;
      }
#endif
      out[i] = densityRateSumPortable(a, b, e, x[i], v[i]) +
               stiffnessSumPortable(a, k.data(), b, e, x[i], k[i]);
    }
    benchmark::DoNotOptimize(out.data());
  }
  state.SetItemsProcessed(state.iterations() * std::int64_t(nl.pairCount()));
}
BENCHMARK(BM_DfsphPairSums)->ArgName("avx2")->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

// SPlisHSPlasH's DamBreakModel at r = 0.0125 m: 59,319 fluid particles (peer_dam_break.h).
std::unique_ptr<Solver> damBreak() {
  auto solver = std::make_unique<Solver>(il::bench::peerDamBreakSettings(kRadius));
  il::bench::addPeerDamBreak(*solver);
  return solver;
}

void report(benchmark::State& state, const Solver& solver, std::int64_t steps, double iters,
            double divIters, double maxErr) {
  const double n = double(solver.particleCount());
  state.SetItemsProcessed(steps * std::int64_t(n));
  state.counters["fluid_particles"] = n;
  state.counters["boundary_particles"] = double(solver.boundaryPositions().size());
  state.counters["mean_pressure_iterations"] = iters / double(steps);
  state.counters["mean_divergence_iterations"] = divIters / double(steps);
  state.counters["max_density_error_percent"] = maxErr;
  state.counters["simulated_seconds"] = solver.timeSeconds();
  const auto mem = solver.memoryUsage();
  state.counters["fluid_bytes_per_particle"] = double(mem.fluidBytes + mem.neighborBytes) / n;
  state.counters["boundary_bytes_per_particle"] =
      double(mem.boundaryBytes) / double(solver.boundaryPositions().size());
  // SPlisHSPlasH 2.16 on this machine, 2 threads: 7.2e5 particle-steps/s (issue 3; 6.6-7.5e5
  // in session 6 at 59 k particles). scripts/bench_vs_peer.py measures it in the same run.
  state.counters["vs_splishsplash"] =
      benchmark::Counter(double(steps) * n / 7.2e5, benchmark::Counter::kIsRate);
}

// Argument: TBB threads. One thread gives the CPU cost that compares across loaded
// machines (the main figure); two is the 2-core target.
void BM_DfsphDamBreakSteps(benchmark::State& state) {
  const tbb::global_control threads(tbb::global_control::max_allowed_parallelism,
                                    std::size_t(state.range(0)));
  auto solver = damBreak();
  std::int64_t steps = 0;
  double iters = 0, divIters = 0, maxErr = 0;
  try {
    solver->step();  // first step sorts and samples; not representative
  } catch (const il::RuntimeFailure& e) {
    state.SkipWithError(e.what());
    return;
  }
  for (auto _ : state) {
    try {
      solver->step();
    } catch (const il::RuntimeFailure& e) {
      state.SkipWithError(e.what());
      break;
    }
    ++steps;
    iters += solver->lastStats().pressureIterations;
    divIters += solver->lastStats().divergenceIterations;
    maxErr = std::max(maxErr, solver->lastStats().densityErrorPercent);
  }
  report(state, *solver, steps, iters, divIters, maxErr);
}
BENCHMARK(BM_DfsphDamBreakSteps)
    ->ArgName("threads")
    ->Arg(1)
    ->Arg(2)
    ->Iterations(30)
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond);

// The full run: 1.0 s simulated (SPlisHSPlasH: 473 steps, 39 s on 2 threads).
void BM_DfsphDamBreakOneSecond(benchmark::State& state) {
  const tbb::global_control threads(tbb::global_control::max_allowed_parallelism,
                                    std::size_t(state.range(0)));
  for (auto _ : state) {
    state.PauseTiming();
    auto solver = damBreak();
    std::int64_t steps = 0;
    double iters = 0, divIters = 0, maxErr = 0;
    solver->addStepCallback([&](const Solver& s) {
      ++steps;
      iters += s.lastStats().pressureIterations;
      divIters += s.lastStats().divergenceIterations;
      maxErr = std::max(maxErr, s.lastStats().densityErrorPercent);
    });
    state.ResumeTiming();
    try {
      solver->advance(1.0);
    } catch (const il::RuntimeFailure& e) {
      state.SkipWithError(e.what());
      break;
    }
    state.PauseTiming();
    report(state, *solver, steps, iters, divIters, maxErr);
    state.counters["steps"] = double(steps);
    state.ResumeTiming();
  }
}
// Two threads only (the figure, ~30 s); run with --benchmark_filter and a
// `taskset -c 0` for the one-thread CPU time.
BENCHMARK(BM_DfsphDamBreakOneSecond)
    ->ArgName("threads")
    ->Arg(2)
    ->Iterations(1)
    ->UseRealTime()
    ->Unit(benchmark::kSecond);

}  // namespace
