#include "il/landscape/recorder.h"

#include <gtest/gtest.h>

#include <limits>

#include "il/core/error.h"
#include "il/core/random.h"
#include "il/scenes/procedural.h"
#include "landscape_test_util.h"

namespace il::landscape {
namespace {

struct Fixture {
  TriangleMesh object = scenes::makeChair();
  InteractionSpace space = InteractionSpace::around(object.bounds(), 0.5f);
  SensorField field = SensorField::build(object, space, SensorSettings{}, 5);
};

TEST(Recorder, BinsEveryParticleInsideIntoTheSensorThatHoldsIt) {
  Fixture f;
  Rng rng(9);
  il::testing::Particles p;
  const Aabb grown(f.space.box.min() - Vec3f::Constant(0.5f),
                   f.space.box.max() + Vec3f::Constant(0.5f));
  for (ParticleId id = 0; id < 20000; ++id) {
    const Vec3f x(rng.uniform(grown.min().x(), grown.max().x()),
                  rng.uniform(grown.min().y(), grown.max().y()),
                  rng.uniform(grown.min().z(), grown.max().z()));
    p.add(1000 + id, x, Vec3f(1, 2, 3));
  }
  Recorder recorder(f.field, {.max_samples = 1'000'000});
  recorder.record(0.5, p.view());
  std::size_t expected = 0, n = 0;
  for (std::size_t i = 0; i < p.x.size(); ++i) {
    const std::int32_t s = f.field.findBruteForce(p.x[i]);
    if (s < 0) continue;
    ++expected;
    // Samples keep the driver's order.
    while (n < recorder.samples().size() && recorder.samples()[n].particle != p.ids[i]) ++n;
    ASSERT_LT(n, recorder.samples().size());
    EXPECT_EQ(recorder.samples()[n].sensor, s);
    EXPECT_EQ(recorder.samples()[n].position, p.x[i]);
    EXPECT_EQ(recorder.samples()[n].frame, 0u);
  }
  EXPECT_EQ(recorder.samples().size(), expected);
  EXPECT_LT(expected, p.x.size());  // some were outside U
  EXPECT_EQ(recorder.frameTimes(), std::vector<double>{0.5});
  EXPECT_EQ(recorder.distinctParticles(), expected);
}

TEST(Recorder, RejectsBadInputWithClearErrors) {
  Fixture f;
  Recorder recorder(f.field, {.max_samples = 3});
  il::testing::Particles p;
  p.add(7, Vec3f(0, 0, 0.5f), Vec3f::Zero());
  recorder.record(0.0, p.view());
  EXPECT_THROW(recorder.record(0.0, p.view()), DataError);  // time must increase

  il::testing::Particles nan = p;
  nan.v[0].x() = std::numeric_limits<float>::quiet_NaN();
  try {
    recorder.record(1.0, nan.view());
    FAIL();
  } catch (const RuntimeFailure& e) {
    EXPECT_NE(std::string(e.what()).find("particle 7"), std::string::npos) << e.what();
  }

  il::testing::Particles many;
  for (int i = 0; i < 3; ++i) many.add(i, Vec3f(0, 0, 0.5f), Vec3f::Zero());
  EXPECT_THROW(recorder.record(2.0, many.view()), RuntimeFailure);  // 1 + 3 > max 3
  EXPECT_EQ(recorder.samples().size(), 1u);                         // nothing half-recorded

  ParticleView broken = p.view();
  broken.velocities = {};
  EXPECT_THROW(recorder.record(3.0, broken), DataError);
}

TEST(CaptureSettings, ValidateNamesTheField) {
  CaptureSettings c;
  c.dt_seconds = 0;
  try {
    c.validate();
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("/capture/dt_seconds"), std::string::npos);
  }
  c = {};
  c.duration_seconds = 0.01;
  EXPECT_THROW(c.validate(), ConfigError);
}

}  // namespace
}  // namespace il::landscape
