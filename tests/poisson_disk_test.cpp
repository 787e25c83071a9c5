#include "landscape/poisson_disk.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "core/error.h"
#include "core/surface_sampling.h"

namespace il::landscape {
namespace {

/// UV sphere; enough rings that its area is within 1% of 4 pi r^2.
TriangleMesh makeSphere(float radius, int rings = 48, int segments = 96) {
  TriangleMesh mesh;
  for (int i = 0; i <= rings; ++i) {
    const double theta = std::numbers::pi * i / rings;
    for (int j = 0; j < segments; ++j) {
      const double phi = 2.0 * std::numbers::pi * j / segments;
      mesh.vertices.emplace_back(float(radius * std::sin(theta) * std::cos(phi)),
                                 float(radius * std::sin(theta) * std::sin(phi)),
                                 float(radius * std::cos(theta)));
    }
  }
  auto at = [&](int i, int j) { return std::uint32_t(i * segments + (j % segments)); };
  for (int i = 0; i < rings; ++i) {
    for (int j = 0; j < segments; ++j) {
      mesh.triangles.push_back({at(i, j), at(i + 1, j), at(i + 1, j + 1)});
      mesh.triangles.push_back({at(i, j), at(i + 1, j + 1), at(i, j + 1)});
    }
  }
  return mesh;
}

/// Axis-aligned box as 12 triangles.
void appendBox(TriangleMesh& mesh, const Vec3f& lo, const Vec3f& hi) {
  const auto base = std::uint32_t(mesh.vertices.size());
  for (int k = 0; k < 8; ++k) {
    mesh.vertices.emplace_back(k & 1 ? hi.x() : lo.x(), k & 2 ? hi.y() : lo.y(),
                               k & 4 ? hi.z() : lo.z());
  }
  const std::uint32_t faces[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4},
                                     {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
  for (const auto& f : faces) {
    mesh.triangles.push_back({base + f[0], base + f[1], base + f[2]});
    mesh.triangles.push_back({base + f[0], base + f[2], base + f[3]});
  }
}

/// A chair of boxes, about 1 x 1.45 x 1 units: seat, four legs, back rest.
TriangleMesh makeChair() {
  TriangleMesh mesh;
  appendBox(mesh, {-0.5f, 0.40f, -0.5f}, {0.5f, 0.5f, 0.5f});
  for (float x : {-0.5f, 0.42f}) {
    for (float z : {-0.5f, 0.42f}) appendBox(mesh, {x, -0.05f, z}, {x + 0.08f, 0.40f, z + 0.08f});
  }
  appendBox(mesh, {-0.5f, 0.5f, -0.5f}, {0.5f, 1.4f, -0.42f});
  return mesh;
}

void expectAllPairsFartherThan(const std::vector<Vec3f>& samples, float c) {
  const float c2 = c * c;
  std::size_t violations = 0;
  for (std::size_t i = 0; i < samples.size(); ++i) {
    for (std::size_t j = i + 1; j < samples.size(); ++j) {
      if (!((samples[i] - samples[j]).squaredNorm() > c2)) ++violations;
    }
  }
  EXPECT_EQ(violations, 0u);
}

TEST(PoissonDisk, AllPairsFartherThanMinDistance) {
  const TriangleMesh sphere = makeSphere(0.75f);
  const float c = 0.1f;
  const auto samples = poissonDiskSamples(sphere, c, 30.f, 1);
  expectAllPairsFartherThan(samples, c);
  // Random sequential adsorption jams near 0.55 of the plane covered by disks of radius
  // c/2, i.e. ~0.7 samples per c^2; hexagonal packing bounds it by 1.155.
  const double perArea = double(samples.size()) * c * c / sphere.area();
  EXPECT_GT(perArea, 0.5);
  EXPECT_LT(perArea, 1.155);
}

TEST(PoissonDisk, ChairPairsFartherThanMinDistance) {
  const auto samples = poissonDiskSamples(makeChair(), 0.05f, 30.f, 2);
  EXPECT_GT(samples.size(), 100u);
  expectAllPairsFartherThan(samples, 0.05f);
}

TEST(PoissonDisk, MatchesBruteForceForSameSeed) {
  for (std::uint64_t seed : {1u, 17u, 12345u}) {
    const TriangleMesh sphere = makeSphere(0.75f);
    EXPECT_EQ(poissonDiskSamples(sphere, 0.1f, 30.f, seed),
              poissonDiskSamplesBruteForce(sphere, 0.1f, 30.f, seed));
    const TriangleMesh chair = makeChair();
    EXPECT_EQ(poissonDiskSamples(chair, 0.07f, 20.f, seed),
              poissonDiskSamplesBruteForce(chair, 0.07f, 20.f, seed));
  }
}

TEST(PoissonDisk, DeterministicForSeedAndSeedsDiffer) {
  const TriangleMesh sphere = makeSphere(0.75f);
  const auto a = poissonDiskSamples(sphere, 0.1f, 30.f, 5);
  EXPECT_EQ(a, poissonDiskSamples(sphere, 0.1f, 30.f, 5));
  EXPECT_NE(a, poissonDiskSamples(sphere, 0.1f, 30.f, 6));
}

TEST(PoissonDisk, NearMaximalCoverage) {
  // With 30 darts per expected sample a hole of radius c survives with probability
  // ~exp(-30 pi): every surface point is within 2c of a sample.
  const TriangleMesh chair = makeChair();
  const float c = 0.05f;
  const auto samples = poissonDiskSamples(chair, c, 30.f, 3);
  const auto probes = sampleSurface(chair, 20000, 99);
  float worst = 0.f;
  for (const SurfaceSample& probe : probes) {
    const Vec3f p = probe.position(chair);
    float best = INFINITY;
    for (const Vec3f& s : samples) best = std::min(best, (p - s).squaredNorm());
    worst = std::max(worst, std::sqrt(best));
  }
  EXPECT_LE(worst, 2.f * c);
}

TEST(PoissonDisk, ZeroAreaMeshIsDataError) {
  TriangleMesh flat;
  flat.vertices = {{0, 0, 0}, {1, 0, 0}, {2, 0, 0}};
  flat.triangles = {{0, 1, 2}};
  EXPECT_THROW(poissonDiskSamples(flat, 0.1f, 30.f, 1), DataError);
  EXPECT_THROW(poissonDiskSamplesBruteForce(flat, 0.1f, 30.f, 1), DataError);
  EXPECT_THROW(poissonDiskSamples(TriangleMesh{}, 0.1f, 30.f, 1), DataError);
}

TEST(PoissonDisk, BadParametersAreConfigErrors) {
  const TriangleMesh sphere = makeSphere(0.75f, 8, 16);
  EXPECT_THROW(poissonDiskSamples(sphere, 0.f, 30.f, 1), ConfigError);
  EXPECT_THROW(poissonDiskSamples(sphere, -0.1f, 30.f, 1), ConfigError);
  EXPECT_THROW(poissonDiskSamples(sphere, NAN, 30.f, 1), ConfigError);
  EXPECT_THROW(poissonDiskSamples(sphere, 0.1f, 0.f, 1), ConfigError);
  EXPECT_THROW(poissonDiskSamplesBruteForce(sphere, 0.f, 30.f, 1), ConfigError);
  // ~2e14 candidates: refused up front instead of running for hours.
  try {
    poissonDiskSamples(sphere, 1e-6f, 30.f, 1);
    ADD_FAILURE() << "expected ConfigError";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("minDistance"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace il::landscape
