// Linear blend skinning throughput (vertices/s) at a realistic character size: 50k vertices,
// 4 influences each, 64 joints. BM_SkinVertices is the library path (skinVertices: CSR weights,
// TBB over vertices); BM_NaiveMatrixBlend is the textbook single-threaded loop that blends the
// 4x4 matrices per vertex and then transforms, measured in the same run so that the figure is
// a ratio. BM_SkinVerticesOneThread separates the per-vertex kernel from the parallel speed-up.
// BM_SkinnedDriverAdvance is one 25 ms capture step of the driver at 2,000 particles (three
// poses and three skinnings of the used corners for the central-difference velocities).

#include <benchmark/benchmark.h>
#include <tbb/global_control.h>

#include <cmath>
#include <vector>

#include "il/core/random.h"
#include "il/drivers/skinned_driver.h"
#include "il/drivers/skinned_mesh.h"

using namespace il;
using namespace il::drivers;

namespace {

constexpr int kJoints = 64;
constexpr int kInfluences = 4;

/// A 250 x 200 grid (50,000 vertices) on a 64-joint chain with 4 random influences per vertex
/// and a clip that bends every joint.
const SkinnedModel& benchModel() {
  static const SkinnedModel model = [] {
    SkinnedModel m;
    m.source = "bench";
    const int nx = 250, ny = 200;
    for (int y = 0; y < ny; ++y) {
      for (int x = 0; x < nx; ++x) {
        m.bind_mesh.vertices.push_back(Vec3f(x * 0.01f, y * 0.01f, 0.1f * std::sin(0.1f * x)));
      }
    }
    for (int y = 0; y + 1 < ny; ++y) {
      for (int x = 0; x + 1 < nx; ++x) {
        const auto a = static_cast<std::uint32_t>(y * nx + x);
        m.bind_mesh.triangles.push_back({a, a + 1, a + nx + 1});
        m.bind_mesh.triangles.push_back({a, a + nx + 1, a + nx});
      }
    }
    for (int j = 0; j < kJoints; ++j) {
      Joint joint;
      joint.name = std::to_string(j);  // ("j" + to_string trips GCC 12's false -Wrestrict)
      joint.parent = j - 1;
      joint.bind_local.translation = Vec3f(j == 0 ? 0.f : 2.5f / kJoints, 0, 0);
      m.skeleton.joints.push_back(joint);
    }
    setInverseBindFromBindPose(m.skeleton);
    Rng rng(11);
    for (std::size_t v = 0; v < m.bind_mesh.vertexCount(); ++v) {
      std::uint32_t js[kInfluences];
      float ws[kInfluences];
      for (int k = 0; k < kInfluences; ++k) {
        js[k] = static_cast<std::uint32_t>(rng.below(kJoints));
        ws[k] = static_cast<float>(0.1 + rng.uniform());
      }
      m.skin.addVertex(js, ws);
    }
    normalizeSkinWeights(m.skin, m.source);
    AnimationClip bend{"bend", 1.0, {}};
    for (int j = 1; j < kJoints; ++j) {
      JointChannel c;
      c.joint = j;
      c.rotation_keys = {{0.0, Quatf::Identity()},
                         {1.0, Quatf(Eigen::AngleAxisf(0.05f, Vec3f::UnitZ()))}};
      bend.channels.push_back(c);
    }
    m.clips.push_back(bend);
    return m;
  }();
  return model;
}

std::vector<Affine3f> benchMatrices() {
  const SkinnedModel& m = benchModel();
  const auto local = sampleLocalPose(m.skeleton, m.clips[0], 0.5);
  return skinningMatrices(m.skeleton, globalPose(m.skeleton, local));
}

void BM_SkinVertices(benchmark::State& state) {
  const SkinnedModel& m = benchModel();
  const std::vector<Affine3f> matrices = benchMatrices();
  std::vector<Vec3f> out(m.bind_mesh.vertexCount());
  for (auto _ : state) {
    skinVertices(m, matrices, out);
    benchmark::DoNotOptimize(out.data());
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(state.iterations() * static_cast<int64_t>(out.size()));
}
BENCHMARK(BM_SkinVertices)->Unit(benchmark::kMicrosecond)->UseRealTime();

// The same on one thread: the per-vertex cost without TBB, against the naive loop.
void BM_SkinVerticesOneThread(benchmark::State& state) {
  tbb::global_control limit(tbb::global_control::max_allowed_parallelism, 1);
  BM_SkinVertices(state);
}
BENCHMARK(BM_SkinVerticesOneThread)->Unit(benchmark::kMicrosecond)->UseRealTime();

void BM_NaiveMatrixBlend(benchmark::State& state) {
  const SkinnedModel& m = benchModel();
  const std::vector<Affine3f> affine = benchMatrices();
  std::vector<Eigen::Matrix4f> matrices;
  for (const Affine3f& a : affine) matrices.push_back(a.matrix());
  std::vector<Vec3f> out(m.bind_mesh.vertexCount());
  for (auto _ : state) {
    for (std::size_t v = 0; v < out.size(); ++v) {
      Eigen::Matrix4f blended = Eigen::Matrix4f::Zero();
      for (std::uint32_t k = m.skin.offsets[v]; k < m.skin.offsets[v + 1]; ++k) {
        blended += m.skin.weights[k] * matrices[m.skin.joints[k]];
      }
      out[v] = (blended * m.bind_mesh.vertices[v].homogeneous()).head<3>();
    }
    benchmark::DoNotOptimize(out.data());
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(state.iterations() * static_cast<int64_t>(out.size()));
}
BENCHMARK(BM_NaiveMatrixBlend)->Unit(benchmark::kMicrosecond)->UseRealTime();

void BM_SkinnedDriverAdvance(benchmark::State& state) {
  SkinnedDriverSettings settings;  // paper defaults: 2,000 particles
  settings.loop = true;
  SkinnedMeshDriver driver(benchModel(), settings);
  for (auto _ : state) {
    driver.advance(0.025);  // the default capture step
    benchmark::DoNotOptimize(driver.particles().positions.data());
  }
  state.SetItemsProcessed(state.iterations() * static_cast<int64_t>(driver.particles().size()));
}
BENCHMARK(BM_SkinnedDriverAdvance)->Unit(benchmark::kMicrosecond)->UseRealTime();

}  // namespace
