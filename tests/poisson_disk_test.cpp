#include "il/landscape/poisson_disk.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "il/core/error.h"
#include "il/core/surface_sampling.h"
#include "il/scenes/procedural.h"

namespace il::landscape {
namespace {

/// UV sphere; 48 rings of 96 segments by default, enough that its area is within 1 % of
/// 4 pi r^2.
TriangleMesh makeSphere(float radius, int rings = 48, int segments = 96) {
  return scenes::makeSphere(radius, segments, rings);
}

using scenes::makeChair;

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
