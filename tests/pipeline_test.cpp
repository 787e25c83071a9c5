#include "il/scenes/pipeline.h"

#include <fstream>
#include <memory>

#include <gtest/gtest.h>

#include "il/core/error.h"
#include "il/core/random.h"
#include "il/landscape/signature_io.h"
#include "il/scenes/driver_registry.h"
#include "il/scenes/procedural.h"
#include "il/scenes/runner.h"
#include "il/scenes/scene.h"

namespace il::scenes {
namespace {

/// Particles on random circles about the z axis, turning at `omega` rad/s: the seed decides
/// the circles, so a wrong seed stream changes the signature.
class SwirlDriver : public drivers::MotionDriver {
 public:
  SwirlDriver(std::size_t count, double omega, std::uint64_t seed) : omega_(omega) {
    Rng rng(seed);
    for (std::size_t i = 0; i < count; ++i) {
      ids_.push_back(i);
      radius_.push_back(static_cast<float>(rng.uniform(0.05, 0.5)));
      phase_.push_back(static_cast<float>(rng.uniform(0.0, 6.28)));
      height_.push_back(static_cast<float>(rng.uniform(0.0, 1.0)));
    }
    x_.resize(count);
    v_.resize(count);
    place();
  }
  ParticleView particles() const override { return {ids_, x_, v_}; }
  bool finished() const override { return false; }
  std::string kind() const override { return "swirl"; }

 protected:
  void onAdvance(double) override { place(); }

 private:
  void place() {
    const auto t = static_cast<float>(timeSeconds());
    const auto w = static_cast<float>(omega_);
    for (std::size_t i = 0; i < ids_.size(); ++i) {
      const float a = phase_[i] + w * t;
      x_[i] = Vec3f(radius_[i] * std::cos(a), radius_[i] * std::sin(a), height_[i]);
      v_[i] = Vec3f(-w * x_[i].y(), w * x_[i].x(), 0.f);
    }
  }
  double omega_;
  std::vector<ParticleId> ids_;
  std::vector<float> radius_, phase_, height_;
  std::vector<Vec3f> x_, v_;
};

DriverRegistry swirlRegistry() {
  DriverRegistry registry;
  registry.add("swirl", [](ObjectReader& r, const DriverLoadContext&) {
    std::size_t count = 500;
    double omega = 1.0;
    r.optional("particle_count", count);
    r.optional("omega", omega);
    if (!(omega > 0)) r.fail("omega", "must be > 0");
    return DriverFactory([count, omega](const DriverBuildContext& ctx) {
      return std::make_unique<SwirlDriver>(count, omega, ctx.seed);
    });
  });
  return registry;
}

constexpr const char* kSwirlDriver = R"("type": "swirl", "particle_count": 800, "omega": 2.5)";

// Settings away from every default, so that a default leaking into the metadata shows.
constexpr const char* kScene = R"({
  "name": "swirl_cup", "seed": 5,
  "object": { "mesh": "builtin:cup" },
  "interaction_space": { "margin": 0.3 },
  "drivers": [ { "type": "swirl", "particle_count": 800, "omega": 2.5 } ],
  "capture": { "dt_seconds": 0.02, "duration_seconds": 0.6 },
  "landscape": { "sensors": { "sample_distance": 0.03, "max_depth": 7 },
                 "encoder": { "field_resolution": 4, "bins": 12, "time_spans": 4 } }
})";

/// kScene's settings, assembled in code.
LandscapeSettings sceneSettings() {
  LandscapeSettings settings;
  settings.interaction_space.margin = 0.3;
  settings.sensors.sample_distance = 0.03;
  settings.sensors.max_depth = 7;
  settings.capture.dt_seconds = 0.02;
  settings.capture.duration_seconds = 0.6;
  settings.encoder.field_resolution = 4;
  settings.encoder.bins = 12;
  settings.encoder.time_spans = 4;
  return settings;
}

TEST(Pipeline, HandBuiltRunEqualsSceneFileRunBitForBit) {
  const Scene scene = parseScene(kScene, "swirl_cup.json", swirlRegistry());
  const RunResult fromFile = runScene(scene, {});

  // The same run assembled in code: the object, the settings, the driver and the identity.
  const TriangleMesh object = builtinMesh("cup");
  const LandscapeSettings settings = sceneSettings();
  SwirlDriver driver(800, 2.5, driverSeed(5, 0));
  const PipelineResult byHand = runPipeline(object, settings, driver, {scene.name, scene.hash, 5});

  EXPECT_EQ(landscape::signatureToJson(byHand.signature),
            landscape::signatureToJson(fromFile.signature));
}

TEST(Pipeline, ProvenanceIsTheRunsOwn) {
  LandscapeSettings settings = sceneSettings();
  settings.capture.duration_seconds = 0.4;
  settings.encoder.time_spans = 2;
  SwirlDriver driver(300, 1.0, 9);
  const TriangleMesh object = builtinMesh("cup");
  const PipelineResult r = runPipeline(object, settings, driver, {"by_hand", "", 42});
  const landscape::Signature& sig = r.signature;
  EXPECT_EQ(sig.scene_name, "by_hand");
  EXPECT_EQ(sig.seed, 42u);
  EXPECT_EQ(sig.scene_hash, pipelineHash(object, settings, driver));
  EXPECT_EQ(sig.scene_hash.size(), 16u);
  EXPECT_EQ(sig.settings.sample_distance, 0.03);
  EXPECT_EQ(sig.settings.max_depth, 7);
  EXPECT_EQ(sig.settings.capture_dt_seconds, 0.02);
  EXPECT_EQ(sig.settings.time_spans, 2);
  EXPECT_EQ(sig.stats.frames, 21u);
  EXPECT_EQ(sig.stats.sensors, r.sensor_field->sensors().size());
  EXPECT_EQ(sig.stats.particles, r.recorder->distinctParticles());
  EXPECT_GT(sig.stats.particles, 100u);  // about half the 300 circles cross the space
  EXPECT_LE(sig.stats.particles, 300u);

  // The hash follows the inputs.
  LandscapeSettings other = settings;
  other.capture.duration_seconds = 0.5;
  EXPECT_NE(pipelineHash(object, other, driver), sig.scene_hash);
  // The provenance survives the binary format.
  const auto file = std::filesystem::path(IL_TEST_OUTPUT_DIR) / "pipeline_provenance.sig";
  std::filesystem::create_directories(file.parent_path());
  landscape::writeSignatureBinary(file, sig);
  EXPECT_EQ(landscape::signatureToJson(landscape::readSignature(file)),
            landscape::signatureToJson(sig));
}

TEST(Pipeline, RefusesWhatWouldGiveWrongMetadata) {
  const TriangleMesh object = builtinMesh("cup");
  SwirlDriver driver(10, 1.0, 1);
  EXPECT_THROW(runPipeline(object, {}, driver, {"", "", 0}), ConfigError);  // no name
  driver.advance(0.1);
  try {
    runPipeline(object, {}, driver, {"late", "", 0});
    FAIL() << "a driver past t = 0 was captured";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("swirl driver is at t = 0.1"), std::string::npos)
        << e.what();
  }
  LandscapeSettings bad;
  bad.capture.dt_seconds = -1;
  SwirlDriver fresh(10, 1.0, 1);
  EXPECT_THROW(runPipeline(object, bad, fresh, {"bad", "", 0}), ConfigError);
}

/// Particles far outside any interaction space.
class FarAwayDriver : public drivers::MotionDriver {
 public:
  ParticleView particles() const override { return {ids_, x_, v_}; }
  bool finished() const override { return false; }
  std::string kind() const override { return "far_away"; }

 protected:
  void onAdvance(double) override {}

 private:
  std::vector<ParticleId> ids_{1, 2};
  std::vector<Vec3f> x_{Vec3f(100, 0, 0), Vec3f(0, 100, 0)}, v_{Vec3f(1, 0, 0), Vec3f(0, 1, 0)};
};

TEST(Pipeline, ACaptureThatRecordsNothingIsAnErrorUnlessAllowed) {
  const TriangleMesh object = builtinMesh("cup");
  LandscapeSettings settings;
  settings.capture.duration_seconds = 0.1;
  FarAwayDriver driver;
  try {
    runPipeline(object, settings, driver, {"far", "", 1});
    FAIL() << "an empty capture passed";
  } catch (const RuntimeFailure& e) {
    EXPECT_NE(
        std::string(e.what()).find("capture recorded no samples: no motion particle of the "
                                   "far_away driver entered the interaction space in 5 frames"),
        std::string::npos)
        << e.what();
  }
  settings.capture.allow_empty = true;
  FarAwayDriver again;
  const PipelineResult r = runPipeline(object, settings, again, {"far", "", 1});
  EXPECT_TRUE(r.signature.full().empty());
}

// An object far smaller than the sensor spacing is refused before the capture: the driver
// is never advanced.
TEST(Pipeline, AnObjectWithTooFewSensorsIsRefusedBeforeTheCapture) {
  TriangleMesh object = builtinMesh("cup");    // 0.3 m across
  for (Vec3f& v : object.vertices) v *= 0.1f;  // 3 cm
  LandscapeSettings settings;
  settings.sensors.sample_distance = 0.02;
  SwirlDriver driver(10, 1.0, 1);
  try {
    runPipeline(object, settings, driver, {"tiny", "", 1});
    FAIL() << "a 3 cm object under a 2 cm sensor spacing ran";
  } catch (const ConfigError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("/landscape/sensors/sample_distance"), std::string::npos) << what;
    EXPECT_NE(what.find("0.03 m across"), std::string::npos) << what;
  }
  EXPECT_EQ(driver.timeSeconds(), 0.0) << "nothing was simulated";
  settings.sensors.sample_distance = 0.002;  // the suggested order of magnitude
  settings.capture.allow_empty = true;       // the swirl may miss so small a space
  SwirlDriver again(10, 1.0, 1);
  EXPECT_NO_THROW(runPipeline(object, settings, again, {"tiny", "", 1}));
}

TEST(DriverRegistry, CustomTypesAreCheckedWithTheirJsonPath) {
  const DriverRegistry registry = swirlRegistry();
  EXPECT_TRUE(registry.has("swirl"));
  EXPECT_TRUE(registry.has("sph"));
  EXPECT_FALSE(registry.has("vortex"));
  const std::vector<std::string> types = registry.types();
  EXPECT_EQ(types.back(), "swirl");

  auto message = [&](const std::string& text, const DriverRegistry& r) {
    try {
      parseScene(text, "s.json", r);
    } catch (const ConfigError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  std::string scene = kScene;
  const std::string bad = scene.replace(scene.find("\"omega\": 2.5"), 12, "\"omega\": -1");
  EXPECT_EQ(message(bad, registry), "s.json: /drivers/0/omega must be > 0");
  scene = kScene;
  const std::string unknown = scene.replace(scene.find("\"omega\": 2.5"), 12, "\"omeg\": 2.5");
  EXPECT_NE(message(unknown, registry).find("s.json: /drivers/0/omeg: unknown key"),
            std::string::npos);
  // Without the registration, the type is unknown and the message lists what is known.
  EXPECT_NE(message(kScene, DriverRegistry{})
                .find("/drivers/0/type is 'swirl' (valid: rigid, replay, sph, skinned)"),
            std::string::npos);
}

TEST(DriverRegistry, RefusesBuiltinAndDuplicateNames) {
  DriverRegistry registry = swirlRegistry();
  auto reader = [](ObjectReader&, const DriverLoadContext&) { return DriverFactory(); };
  EXPECT_THROW(registry.add("sph", reader), ConfigError);
  EXPECT_THROW(registry.add("swirl", reader), ConfigError);
  EXPECT_THROW(registry.add("", reader), ConfigError);
  EXPECT_THROW(registry.add("empty", DriverReader()), ConfigError);
  // A reader that returns no factory is an error at load, naming the type.
  registry.add("empty", reader);
  std::string scene = kScene;
  scene.replace(scene.find(kSwirlDriver), std::string_view(kSwirlDriver).size(),
                "\"type\": \"empty\"");
  EXPECT_THROW(parseScene(scene, "s.json", registry), ConfigError);
}

TEST(DriverRegistry, FilesACustomDriverReadsCountInTheSceneHash) {
  const auto dir = std::filesystem::path(IL_TEST_OUTPUT_DIR) / "registry_hash";
  std::filesystem::create_directories(dir);
  const auto data = dir / "flow.txt";
  DriverRegistry registry = swirlRegistry();
  registry.add("from_file", [](ObjectReader& r, const DriverLoadContext& ctx) {
    const auto file = ctx.scene_dir / r.required<std::string>("file");
    ctx.hashed_files->push_back(file);
    return DriverFactory(
        [](const DriverBuildContext&) { return std::make_unique<SwirlDriver>(10, 1.0, 1); });
  });
  std::string scene = kScene;
  scene.replace(scene.find(kSwirlDriver), std::string_view(kSwirlDriver).size(),
                "\"type\": \"from_file\", \"file\": \"flow.txt\"");
  std::ofstream(data) << "one";
  const std::string first = parseScene(scene, dir / "s.json", registry).hash;
  std::ofstream(data) << "two";
  EXPECT_NE(parseScene(scene, dir / "s.json", registry).hash, first);
}

}  // namespace
}  // namespace il::scenes
