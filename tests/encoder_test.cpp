#include "il/landscape/encoder.h"

#include <gtest/gtest.h>

#include <numeric>

#include <tbb/global_control.h>

#include "il/core/error.h"
#include "il/core/random.h"
#include "il/landscape/signature_io.h"
#include "il/scenes/procedural.h"
#include "landscape_test_util.h"

namespace il::landscape {
namespace {

/// A chair in a box with a few thousand sensors, and a swirling particle cloud over it.
struct ChairCapture {
  TriangleMesh object = scenes::makeChair();
  InteractionSpace space = InteractionSpace::around(object.bounds(), 0.5f);
  SensorField field = [&] {
    SensorSettings s;
    s.sample_distance = 0.05f;
    return SensorField::build(object, space, s, 7);
  }();
  SurfaceQuery surface{object};
  Recorder recorder{field, {.max_samples = 10'000'000}};

  explicit ChairCapture(int frames = 40) {
    Rng rng(3);
    il::testing::Particles p;
    for (ParticleId id = 0; id < 3000; ++id) {
      p.add(id, Vec3f(rng.uniform(-0.7, 0.7), rng.uniform(-0.7, 0.7), rng.uniform(0, 1.3)),
            Vec3f::Zero());
    }
    for (int f = 0; f < frames; ++f) {
      for (std::size_t i = 0; i < p.x.size(); ++i) {
        const Vec3f& x = p.x[i];
        p.v[i] = Vec3f(-x.y(), x.x(), -0.3f) + 0.1f * Vec3f(rng.uniform(-1, 1), 0, 0);
        p.x[i] += 0.025f * p.v[i];
      }
      recorder.record(0.025 * f, p.view());
    }
  }
};

TEST(Encoder, SameInputGivesBitIdenticalSignatureAtOneAndTwoThreads) {
  ChairCapture capture;
  ASSERT_GT(capture.recorder.samples().size(), 10'000u);
  std::string one, two;
  {
    tbb::global_control limit(tbb::global_control::max_allowed_parallelism, 1);
    one = signatureToJson(encode(capture.recorder, capture.surface, {}, {"test", "", 0}).signature);
  }
  {
    tbb::global_control limit(tbb::global_control::max_allowed_parallelism, 2);
    two = signatureToJson(encode(capture.recorder, capture.surface, {}, {"test", "", 0}).signature);
  }
  EXPECT_EQ(one, two);
}

TEST(Encoder, HistogramsAreNormalisedAndSpansArePrefixes) {
  ChairCapture capture;
  const Signature sig = encode(capture.recorder, capture.surface, {}, {"test", "", 0}).signature;
  ASSERT_EQ(sig.spans.size(), 8u);
  EXPECT_EQ(sig.full().samples, capture.recorder.samples().size());
  EXPECT_EQ(sig.stats.sensors, capture.field.sensors().size());
  for (std::size_t k = 0; k < sig.spans.size(); ++k) {
    const auto& span = sig.spans[k];
    if (k > 0) {
      EXPECT_GE(span.samples, sig.spans[k - 1].samples);
      EXPECT_GE(span.active_sensors, sig.spans[k - 1].active_sensors);
      EXPECT_GT(span.end_time_seconds, sig.spans[k - 1].end_time_seconds);
    }
    for (const auto& h : span.histograms) {
      ASSERT_EQ(h.size(), 16u);
      EXPECT_NEAR(std::accumulate(h.begin(), h.end(), 0.0), 1.0, 1e-12);
    }
  }
  // The first span holds about an eighth of the frames.
  EXPECT_LT(sig.spans[0].samples, sig.full().samples / 4);
  EXPECT_DOUBLE_EQ(sig.full().end_time_seconds, 0.025 * 39);
}

TEST(Encoder, ApproachingTheSurfaceGivesNegativeOrientation) {
  // A sheet of particles falling straight onto a floor box: u points against the normal.
  const TriangleMesh floor = scenes::makeBox(Vec3f(2, 2, 0.1f), Vec3f(0, 0, -0.05f));
  InteractionSpace space;
  space.box = Aabb(Vec3f(-1, -1, 0), Vec3f(1, 1, 1));
  const SensorField field = SensorField::fromSamples({}, space, 4);
  const SurfaceQuery surface(floor);
  EncoderSettings settings;
  settings.time_spans = 1;
  for (float sign : {-1.f, 1.f}) {
    Recorder rec(field, {.max_samples = 1'000'000});
    rec.record(0.0, il::testing::gridParticles(space.box, 8, [&](const Vec3f&) {
                      return Vec3f(0, 0, sign);
                    }).view());
    const Signature sig = encode(rec, surface, settings, {"test", "", 0}).signature;
    const auto& h = sig.full().histograms[5];
    // All mass in the first bin (o = -1) when falling, the last (o = +1) when rising.
    EXPECT_NEAR(sign < 0 ? h.front() : h.back(), 1.0, 1e-12);
  }
}

// Regression (hostile input): velocities above ~1.8e19 are finite floats, but their squares
// are not; the NaN that followed became a bin index far out of range and the histogram write
// crashed. Now no attribute can be non-finite: such a flow is an error naming a particle.
TEST(Encoder, UnrepresentableFlowIsAnErrorNamingParticleAndTime) {
  const TriangleMesh floor = scenes::makeBox(Vec3f(2, 2, 0.1f), Vec3f(0, 0, -0.05f));
  InteractionSpace space;
  space.box = Aabb(Vec3f(-1, -1, 0), Vec3f(1, 1, 1));
  const SensorField field = SensorField::fromSamples({}, space, 4);
  const SurfaceQuery surface(floor);
  for (float speed : {3e38f, 1e20f, 5e19f}) {  // the cell means are half of it
    Recorder rec(field, {.max_samples = 1'000'000});
    rec.record(0.0, il::testing::gridParticles(space.box, 4, [](const Vec3f&) {
                      return Vec3f(1, 0, 0);
                    }).view());
    il::testing::Particles fast = il::testing::gridParticles(
        space.box, 4, [&](const Vec3f& x) { return Vec3f(x.x() > 0.5f ? speed : 1.f, 0, 0); });
    rec.record(0.025, fast.view());
    try {
      encode(rec, surface, {}, {"test", "", 0});
      FAIL() << "speed " << speed << " encoded";
    } catch (const RuntimeFailure& e) {
      const std::string m = e.what();
      EXPECT_NE(m.find("cannot be represented"), std::string::npos) << m;
      EXPECT_NE(m.find("at t = 0.025 s"), std::string::npos) << m;
      EXPECT_NE(m.find("particle "), std::string::npos) << m;
    }
  }
  // Just below the overflow, the flow encodes and every value lands in a valid bin.
  Recorder rec(field, {.max_samples = 1'000'000});
  rec.record(0.0, il::testing::gridParticles(space.box, 4, [](const Vec3f&) {
                    return Vec3f(1e15f, 0, 0);
                  }).view());
  const Signature sig = encode(rec, surface, {}, {"test", "", 0}).signature;
  EXPECT_NEAR(sig.full().histograms[4].back(), 1.0, 1e-12);  // |u| = 1e15 maps to the last bin
}

TEST(Encoder, DistanceWeightFavoursCellsNearTheSurface) {
  // Slow particles near a floor, fast ones above: the distance weight favours the near ones.
  const TriangleMesh floor = scenes::makeBox(Vec3f(4, 4, 0.1f), Vec3f(0, 0, -0.05f));
  InteractionSpace space;
  space.box = Aabb(Vec3f(-1, -1, 0), Vec3f(1, 1, 2));
  const SensorField field = SensorField::fromSamples({}, space, 4);
  const SurfaceQuery surface(floor);
  Recorder rec(field, {.max_samples = 1'000'000});
  il::testing::Particles p = il::testing::gridParticles(space.box, 8, [](const Vec3f& x) {
    return x.z() < 0.25f ? Vec3f(0.1f, 0, 0) : Vec3f(10.f, 0, 0);
  });
  rec.record(0.0, p.view());
  EncoderSettings settings;
  settings.time_spans = 1;
  const Signature sig = encode(rec, surface, settings, {"test", "", 0}).signature;
  const auto& speed = sig.full().histograms[4];
  // Cell layer k sits at height z = (k + 0.5) / 4 in a sensor of size r = 2; its weight is
  // exp(-(z / r)^2). Only the lowest layer is slow (|u| = 0.1 maps to bin 1; |u| = 10 to
  // bin 14), so the slow bin holds that layer's share of the total weight, not 1/8.
  double total = 0.0;
  for (int k = 0; k < 8; ++k) total += std::exp(-std::pow((k + 0.5) * 0.25 / 2.0, 2));
  const double expected = std::exp(-std::pow(0.125 / 2.0, 2)) / total;
  EXPECT_NEAR(speed[1], expected, 1e-5);
  EXPECT_NEAR(speed[14], 1.0 - expected, 1e-5);
  EXPECT_GT(speed[1], 1.0 / 8.0);
}

TEST(Encoder, InvalidSettingsNameTheField) {
  EncoderSettings s;
  s.field_resolution = 1;
  try {
    s.validate();
    FAIL() << "expected ConfigError";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("/landscape/encoder/field_resolution"), std::string::npos);
  }
  s = {};
  s.scales[2] = -1;
  EXPECT_THROW(s.validate(), ConfigError);
}

TEST(Encoder, EmptyCaptureGivesEmptySpans) {
  ChairCapture capture(0);
  Recorder empty(capture.field, {.max_samples = 10});
  il::testing::Particles none;
  empty.record(0.0, none.view());
  const Signature sig = encode(empty, capture.surface, {}, {"test", "", 0}).signature;
  EXPECT_TRUE(sig.full().empty());
  for (const auto& h : sig.full().histograms) {
    EXPECT_EQ(std::accumulate(h.begin(), h.end(), 0.0), 0.0);
  }
}

}  // namespace
}  // namespace il::landscape
