#pragma once
/// @file
/// @brief The one pipeline entry point: an object, landscape settings and any motion driver
/// in, a signature with complete provenance out. The CLI, the Python module, scene files
/// and a user's own program all go through runPipeline().

#include <array>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "il/core/mesh.h"
#include "il/core/progress.h"
#include "il/drivers/motion_driver.h"
#include "il/landscape/encoder.h"
#include "il/landscape/recorder.h"
#include "il/landscape/sensor_field.h"
#include "il/landscape/signature.h"

namespace il::scenes {

/// Where sensors observe (scene key `interaction_space`): the object's bounds plus `margin`
/// on every side, or the explicit box [min, max] when both corners are given.
struct InteractionSpaceSpec {
  double margin = 1.0;
  std::optional<std::array<double, 3>> min, max;

  /// The space around `object`. @throw ConfigError naming `path` on a bad margin or box.
  landscape::InteractionSpace resolve(const TriangleMesh& object,
                                      const std::string& path = "/interaction_space") const;
};

/// Everything the pipeline needs besides the object and the driver (a scene's
/// `interaction_space`, `capture` and `landscape` keys). Defaults are the paper's.
struct LandscapeSettings {
  InteractionSpaceSpec interaction_space;
  landscape::SensorSettings sensors;
  landscape::CaptureSettings capture;
  landscape::EncoderSettings encoder;

  /// @throw ConfigError naming the scene key of the first invalid value.
  void validate() const;
};

/// Seconds spent per stage (kept out of the signature; run.json, dataset timings).
struct RunTimings {
  double sensors = 0, capture = 0, encode = 0, write = 0;
};

/// Called with a capture step's time and the driver at it.
using FrameFn = std::function<void(double seconds, const drivers::MotionDriver& driver)>;

struct PipelineOptions {
  /// Also return the full-capture cell fields of every active sensor (fields.vdb,
  /// saliency, correspondence).
  bool keep_fields = false;
  ProgressFn progress;  ///< stages "sensors", "capture", "encode"
  /// Called after every recorded capture step (t = 0 included) with the step's time and
  /// the driver at it: where visual frames are written (scenes::DriverFrames).
  FrameFn on_frame;
};

/// What one pipeline run made.
struct PipelineResult {
  landscape::Signature signature;  ///< provenance complete (see runPipeline)
  /// The sensors; shared so that callers can keep them beyond the result.
  std::shared_ptr<const landscape::SensorField> sensor_field;
  /// The trajectory samples (refers to *sensor_field).
  std::unique_ptr<landscape::Recorder> recorder;
  /// With PipelineOptions::keep_fields: per active sensor, its full-capture cells.
  std::vector<landscape::SensorCellData> fields;
  RunTimings timings;  ///< sensors, capture and encode
};

/// @brief The seed a scene run gives its driver number `driverIndex` (what
/// DriverBuildContext::seed holds), so that a driver built by hand reproduces a scene run.
/// `base` is the scene's Scene::driverSeedFor(run seed): by default the scene's own seed.
std::uint64_t driverSeed(std::uint64_t base, std::size_t driverIndex);

/// @brief Hash of a run assembled in code: the object's vertices and triangles, every
/// landscape setting and the driver's kind. runPipeline uses it when the identity has none.
std::string pipelineHash(const TriangleMesh& object, const LandscapeSettings& settings,
                         const drivers::MotionDriver& driver);

/// @brief Places sensors around `object`, captures `driver` (frame 0 at t = 0, then one
/// frame per capture step until the duration or the driver's end) and encodes the samples.
///
/// The signature's provenance is filled by construction: the comparability settings from
/// `settings`, the counts from the capture, name, hash and seed from `identity` (the hash
/// from pipelineHash() when empty). The sensors are seeded from `identity.seed` exactly as
/// a scene file run with that seed seeds them, so a driver run here and the same driver run
/// from a scene file give bit-identical signatures. The driver must start at time 0.
/// @throw ConfigError on invalid settings, an identity without a name or a driver that has
///        already advanced; RuntimeFailure when nothing was recorded (unless
///        settings.capture.allow_empty); whatever the driver throws while it runs.
PipelineResult runPipeline(const TriangleMesh& object, const LandscapeSettings& settings,
                           drivers::MotionDriver& driver, landscape::SignatureIdentity identity,
                           const PipelineOptions& options = {});

/// @brief The sensors runPipeline places around `object` for `settings`, from the run seed
/// (stream 1 of it; drivers use streams 100 + driver index, driverSeed).
std::shared_ptr<const landscape::SensorField> buildSensorField(const TriangleMesh& object,
                                                               const LandscapeSettings& settings,
                                                               std::uint64_t seed);

/// @brief The capture loop alone: records frame 0 at t = 0, then advances the driver by the
/// capture step and records, until the duration is reached or the driver is finished;
/// `onFrame` after every recorded step.
void capture(drivers::MotionDriver& driver, landscape::Recorder& recorder,
             const ProgressFn& progress = {}, const FrameFn& onFrame = {});

}  // namespace il::scenes
