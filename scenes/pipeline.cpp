#include "il/scenes/pipeline.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <sstream>
#include <string>

#include "il/core/cpu_features.h"
#include "il/core/error.h"
#include "il/core/hash.h"
#include "il/core/random.h"

namespace il::scenes {
namespace {

using Clock = std::chrono::steady_clock;

double secondsSince(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

template <typename T>
void hashValue(Hasher& h, const T& value) {
  h.update(&value, sizeof(value));
}

}  // namespace

landscape::InteractionSpace InteractionSpaceSpec::resolve(const TriangleMesh& object,
                                                          const std::string& path) const {
  if (min.has_value() != max.has_value()) {
    throw ConfigError(path + ": min and max must be given together");
  }
  landscape::InteractionSpace space;
  if (min) {
    space.box = Aabb(Vec3f(float((*min)[0]), float((*min)[1]), float((*min)[2])),
                     Vec3f(float((*max)[0]), float((*max)[1]), float((*max)[2])));
  } else {
    if (!std::isfinite(margin) || margin < 0.0) {
      throw ConfigError(path + "/margin must be finite and >= 0, got " + std::to_string(margin));
    }
    space = landscape::InteractionSpace::around(object.bounds(), static_cast<float>(margin));
  }
  space.validate(path);
  return space;
}

void LandscapeSettings::validate() const {
  sensors.validate("/landscape/sensors");
  capture.validate("/capture");
  encoder.validate("/landscape/encoder");
}

std::uint64_t driverSeed(std::uint64_t base, std::size_t driverIndex) {
  return Rng::mix(base, 100 + driverIndex);  // the sensors use stream 1
}

std::string pipelineHash(const TriangleMesh& object, const LandscapeSettings& settings,
                         const drivers::MotionDriver& driver) {
  Hasher h;
  h.update("il-pipeline-1");
  const auto& v = object.vertices;
  const auto& t = object.triangles;
  h.update(v.data(), v.size() * sizeof(v[0]));
  h.update(t.data(), t.size() * sizeof(t[0]));
  const InteractionSpaceSpec& space = settings.interaction_space;
  hashValue(h, space.margin);
  if (space.min) hashValue(h, *space.min);
  if (space.max) hashValue(h, *space.max);
  hashValue(h, settings.sensors.sample_distance);
  hashValue(h, settings.sensors.max_depth);
  hashValue(h, settings.sensors.darts_per_sample);
  hashValue(h, settings.capture.dt_seconds);
  hashValue(h, settings.capture.duration_seconds);
  hashValue(h, settings.encoder.field_resolution);
  hashValue(h, settings.encoder.field_mode);
  hashValue(h, settings.encoder.bins);
  hashValue(h, settings.encoder.time_spans);
  hashValue(h, settings.encoder.scales);
  h.update(driver.kind());
  return h.hex();
}

std::shared_ptr<const landscape::SensorField> buildSensorField(const TriangleMesh& object,
                                                               const LandscapeSettings& settings,
                                                               std::uint64_t seed) {
  const landscape::InteractionSpace space = settings.interaction_space.resolve(object);
  return std::make_shared<const landscape::SensorField>(
      landscape::SensorField::build(object, space, settings.sensors, Rng::mix(seed, 1)));
}

namespace {

// Before anything is simulated: an object far smaller than the sensor spacing gets one or
// two sensors, and its "signature" says nothing about it (a 4 cm car under wind_car's 4 cm
// spacing ran to the end with 1 sensor). The floor is 16 sensors (two octree levels of
// cells around the object); the paper's objects have about 3,000.
void requireEnoughSensors(const TriangleMesh& object, const LandscapeSettings& settings,
                          const landscape::SensorField& field) {
  constexpr std::size_t kMinSensors = 16;
  const std::size_t n = field.surfaceSamples().size();
  if (field.sensors().size() >= kMinSensors) return;
  const double c = settings.sensors.sample_distance;
  // Poisson-disk counts scale as 1 / c^2: aim at about 500 samples.
  const double suggested = c * std::sqrt(double(std::max<std::size_t>(n, 1)) / 500.0);
  std::ostringstream os;
  os.precision(3);
  os << "/landscape/sensors/sample_distance: the object, " << object.bounds().sizes().maxCoeff()
     << " m across, gets " << n << " surface sample" << (n == 1 ? "" : "s") << " and "
     << field.sensors().size() << " sensor" << (field.sensors().size() == 1 ? "" : "s")
     << " at a sample distance of " << c << " m; a signature needs at least " << kMinSensors
     << " sensors: set sample_distance to about " << suggested << " m, or scale the object up";
  throw ConfigError(os.str());
}

}  // namespace

void capture(drivers::MotionDriver& driver, landscape::Recorder& recorder,
             const ProgressFn& progress, const FrameFn& onFrame) {
  const landscape::CaptureSettings& settings = recorder.capture();
  // Frame k is at k * dt exactly (no accumulated rounding); the drivers advance by the
  // difference, which is dt up to rounding.
  const std::size_t frames = settings.steps();
  recorder.record(0.0, driver.particles());
  if (onFrame) onFrame(0.0, driver);
  for (std::size_t k = 1; k <= frames && !driver.finished(); ++k) {
    const double t = static_cast<double>(k) * settings.dt_seconds;
    driver.advance(t - driver.timeSeconds());
    recorder.record(t, driver.particles());
    if (onFrame) onFrame(t, driver);
    report(progress, "capture", static_cast<double>(k) / static_cast<double>(frames));
  }
  report(progress, "capture", 1.0);  // also when the driver finished early
}

PipelineResult runPipeline(const TriangleMesh& object, const LandscapeSettings& settings,
                           drivers::MotionDriver& driver, landscape::SignatureIdentity identity,
                           const PipelineOptions& options) {
  requireCpuSupport();
  settings.validate();
  identity.validate();
  if (driver.timeSeconds() != 0.0) {
    throw ConfigError("runPipeline: the " + driver.kind() + " driver is at t = " +
                      std::to_string(driver.timeSeconds()) + " s; a capture starts at t = 0");
  }
  if (identity.scene_hash.empty()) identity.scene_hash = pipelineHash(object, settings, driver);
  PipelineResult result;

  auto start = Clock::now();
  report(options.progress, "sensors", 0.0);
  result.sensor_field = buildSensorField(object, settings, identity.seed);
  requireEnoughSensors(object, settings, *result.sensor_field);
  const SurfaceQuery surface(object);
  report(options.progress, "sensors", 1.0);
  result.timings.sensors = secondsSince(start);

  start = Clock::now();
  result.recorder = std::make_unique<landscape::Recorder>(*result.sensor_field, settings.capture);
  capture(driver, *result.recorder, options.progress, options.on_frame);
  result.timings.capture = secondsSince(start);
  if (result.recorder->samples().empty() && !settings.capture.allow_empty) {
    const auto frames = result.recorder->frameTimes().size();
    throw RuntimeFailure(
        "capture recorded no samples: no motion particle of the " + driver.kind() +
        " driver entered the interaction space in " + std::to_string(frames) + " frames (" +
        std::to_string(result.recorder->frameTimes().back()) +
        " s); check the driver's placement, the space's margin and the duration, or set "
        "capture.allow_empty");
  }

  start = Clock::now();
  landscape::EncodeResult encoded = landscape::encode(
      *result.recorder, surface, settings.encoder, identity, options.keep_fields, options.progress);
  result.signature = std::move(encoded.signature);
  result.fields = std::move(encoded.fields);
  result.timings.encode = secondsSince(start);
  return result;
}

}  // namespace il::scenes
