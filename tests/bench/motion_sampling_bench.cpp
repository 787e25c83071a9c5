// Bilateral farthest point sampling of 2,000 motion particles on a 50k-vertex bumpy sphere
// (target: <= 0.5 s on 2 cores; the paper needed 80-600 s), split into its two stages:
//   Lfs            density from the shrinking-ball local feature size of the 50k candidates
//                  (balls on an 8,000-point subset, as sampleMotionParticles does);
//   LfsAllPoints   the same with a ball for every candidate (the subset's reason);
//   Fps            incremental farthest point selection (one O(n) TBB pass per pick);
//   SampleMotion   the whole sampleMotionParticles() call (candidates + lfs + fps);
//   FpsBruteForce  the O(k^2 n) rescan reference (every step recomputes every candidate's
//                  distance to every pick, as the paper did) on the same 50k candidates with
//                  k = 128 picks, beside Fps/128 on the same input: that pair is the ratio.
// Items are picks (particles) for Fps and candidates for Lfs.

#include <benchmark/benchmark.h>

#include <cmath>
#include <vector>

#include "il/drivers/local_feature_size.h"
#include "il/drivers/motion_sampling.h"
#include "il/scenes/procedural.h"

namespace {

using namespace il;
using namespace il::drivers;

/// UV sphere with 250 x 200 segments (49,752 vertices), displaced radially by smooth bumps so
/// that the lfs varies (bump crests have a smaller radius of curvature than the sphere).
TriangleMesh bumpySphere() {
  TriangleMesh m = scenes::makeSphere(1.f, 250, 200);
  for (Vec3f& v : m.vertices) {
    const float bump = 0.05f * std::sin(7 * v.x()) * std::sin(9 * v.y()) * std::sin(11 * v.z());
    v *= 1.f + bump;
  }
  return m;
}

struct Input {
  TriangleMesh mesh = bumpySphere();
  detail::Candidates candidates;
  std::vector<float> rho;
  Input() {
    MotionSamplingSettings s;
    candidates = detail::motionSamplingCandidates(mesh, s);
    rho = detail::bilateralDensity(mesh, candidates, s);
  }
};

const Input& input() {
  static const Input in;
  return in;
}

void BM_Lfs(benchmark::State& state) {
  const Input& in = input();
  for (auto _ : state) {
    benchmark::DoNotOptimize(detail::bilateralDensity(in.mesh, in.candidates, {}));
  }
  state.SetItemsProcessed(state.iterations() *
                          static_cast<std::int64_t>(in.candidates.positions.size()));
  state.counters["candidates"] = static_cast<double>(in.candidates.positions.size());
}
BENCHMARK(BM_Lfs)->Unit(benchmark::kMillisecond);

// Balls for all 50k candidates instead of the 8,000-point subset: why the subset is used.
void BM_LfsAllPoints(benchmark::State& state) {
  const Input& in = input();
  for (auto _ : state) {
    benchmark::DoNotOptimize(localFeatureSize(in.candidates.positions, in.candidates.normals));
  }
  state.SetItemsProcessed(state.iterations() *
                          static_cast<std::int64_t>(in.candidates.positions.size()));
}
BENCHMARK(BM_LfsAllPoints)->Unit(benchmark::kMillisecond)->Iterations(1);

void BM_Fps(benchmark::State& state) {
  const Input& in = input();
  const auto picks = static_cast<std::size_t>(state.range(0));
  for (auto _ : state) {
    benchmark::DoNotOptimize(
        detail::farthestPointSampling(in.candidates.positions, in.rho, picks, 0));
  }
  state.SetItemsProcessed(state.iterations() * state.range(0));
}
BENCHMARK(BM_Fps)->Arg(128)->Arg(2000)->Unit(benchmark::kMillisecond);

void BM_FpsBruteForce(benchmark::State& state) {
  const Input& in = input();
  const auto picks = static_cast<std::size_t>(state.range(0));
  for (auto _ : state) {
    benchmark::DoNotOptimize(
        detail::farthestPointSamplingBruteForce(in.candidates.positions, in.rho, picks, 0));
  }
  state.SetItemsProcessed(state.iterations() * state.range(0));
}
BENCHMARK(BM_FpsBruteForce)->Arg(128)->Unit(benchmark::kMillisecond)->Iterations(2);

void BM_SampleMotion(benchmark::State& state) {
  const Input& in = input();
  MotionSamplingSettings s;
  s.bilateral = state.range(0) != 0;
  for (auto _ : state) benchmark::DoNotOptimize(sampleMotionParticles(in.mesh, s));
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(s.particle_count));
  state.SetLabel(s.bilateral ? "bilateral" : "plain");
}
BENCHMARK(BM_SampleMotion)->Arg(1)->Arg(0)->Unit(benchmark::kMillisecond);

}  // namespace
