#include "il/analysis/shape_distribution.h"

#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <cmath>

#include "il/core/error.h"
#include "il/scenes/procedural.h"

namespace il::analysis {
namespace {

TEST(ShapeDistribution, UnitSphereMatchesChordLengthDensity) {
  // Chord length between two uniform points on the unit sphere: p(d) = d/2 on [0, 2], so
  // bin [d0, d1) holds (d1² - d0²)/4 and the mean is ∫ d²/2 = 4/3.
  const TriangleMesh sphere = scenes::makeSphere(1.0f, 128, 64);
  D2Options o;
  o.normalization = D2Normalization::None;
  o.range = 2.0;
  o.bins = 20;
  const ShapeDistribution d2 = computeD2(sphere, o);
  ASSERT_EQ(d2.histogram.size(), 20u);
  double sum = 0.0;
  for (int b = 0; b < o.bins; ++b) {
    const double d0 = 0.1 * b, d1 = 0.1 * (b + 1);
    // Sampling noise ~ sqrt(p/n) ≈ 6e-4 for 2^18 pairs; the polygon is ~1e-3 inside the
    // sphere. 3e-3 keeps a margin of both.
    EXPECT_NEAR(d2.histogram[b], (d1 * d1 - d0 * d0) / 4.0, 3e-3) << "bin " << b;
    sum += d2.histogram[b];
  }
  EXPECT_NEAR(sum, 1.0, 1e-12);
  EXPECT_NEAR(d2.mean_distance, 4.0 / 3.0, 5e-3);
  EXPECT_EQ(d2.overflow, 0.0);
}

TEST(ShapeDistribution, NormalisedD2IsScaleInvariantAndSeparatesShapes) {
  const TriangleMesh small = scenes::makeSphere(1.0f, 64, 32);
  TriangleMesh large = small;
  for (auto& v : large.vertices) v *= 3.7f;
  for (D2Normalization n : {D2Normalization::Mean, D2Normalization::Max}) {
    D2Options o;
    o.normalization = n;
    o.range = n == D2Normalization::Mean ? 3.0 : 1.0;
    const ShapeDistribution a = computeD2(small, o);
    o.seed = 2;  // independent samples: only sampling noise may differ
    const ShapeDistribution b = computeD2(large, o);
    EXPECT_NEAR(b.scale / a.scale, 3.7, 0.02);
    EXPECT_LT(d2Distance(a, b), 0.02) << d2NormalizationName(n);
    const ShapeDistribution box = computeD2(scenes::makeBox(Vec3f(4.0f, 0.5f, 0.5f)), o);
    EXPECT_GT(d2Distance(a, box), 0.2) << d2NormalizationName(n);
  }
}

TEST(ShapeDistribution, DeterministicAtAnyThreadCountAndRoundTrips) {
  const TriangleMesh mesh = scenes::makeCup();
  D2Options o;
  o.pairs = 100000;
  ShapeDistribution one, two;
  {
    tbb::global_control limit(tbb::global_control::max_allowed_parallelism, 1);
    one = computeD2(mesh, o);
  }
  {
    tbb::global_control limit(tbb::global_control::max_allowed_parallelism, 2);
    two = computeD2(mesh, o);
  }
  EXPECT_EQ(one.histogram, two.histogram);
  EXPECT_EQ(one.scale, two.scale);
  std::string hash;
  const ShapeDistribution back =
      shapeDistributionFromJson(shapeDistributionToJson(one, "abc"), "mem", &hash);
  EXPECT_EQ(hash, "abc");
  EXPECT_EQ(back.histogram, one.histogram);
  EXPECT_EQ(back.scale, one.scale);
  EXPECT_EQ(d2Distance(back, one), 0.0);
  EXPECT_THROW(shapeDistributionFromJson("{\"format\": \"il-d2\"}", "mem"), IoError);
}

TEST(ShapeDistribution, OptionsAreValidated) {
  D2Options o;
  o.bins = 1;
  EXPECT_THROW(o.validate(), ConfigError);
  o = {};
  o.normalization = D2Normalization::Max;
  o.range = 0.5;
  EXPECT_THROW(o.validate(), ConfigError);
  o = {};
  o.pairs = 10;
  EXPECT_THROW(o.validate(), ConfigError);
  EXPECT_THROW(d2NormalizationFromName("median"), ConfigError);
  D2Options fine;
  fine.bins = 32;
  EXPECT_THROW(d2Distance(computeD2(scenes::makeCup()), computeD2(scenes::makeCup(), fine)),
               IncompatibleError);
}

}  // namespace
}  // namespace il::analysis
