#include "scenes/runner.h"

#include <algorithm>
#include <chrono>
#include <cmath>

#include <tbb/global_control.h>
#include <nlohmann/json.hpp>

#include "core/atomic_file.h"
#include "core/error.h"
#include "core/random.h"
#include "core/vtk.h"
#include "drivers/composite_driver.h"
#include "drivers/replay_driver.h"
#include "drivers/rigid_driver.h"
#include "drivers/skinned_driver.h"
#include "drivers/sph_driver.h"
#include "landscape/field_export.h"
#include "landscape/signature_io.h"
#include "landscape/signature_plot.h"

namespace il::scenes {
namespace {

using Clock = std::chrono::steady_clock;

double secondsSince(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

/// Where the runner keeps the fluid drivers it built, for run.json.
using FluidDrivers = std::vector<const drivers::SphDriver*>;

std::unique_ptr<drivers::MotionDriver> makeSphDriver(const Scene& scene, std::size_t index,
                                                     std::uint64_t seed,
                                                     const std::filesystem::path& framesDir) {
  const DriverSpec& spec = scene.drivers[index];
  drivers::SphDriverSettings settings = spec.sph;
  settings.seed = Rng::mix(seed, 100 + index);
  for (std::size_t k = 0; k < settings.emitters.size(); ++k) {
    if (auto* box = std::get_if<sph::BoxEmitterSettings>(&settings.emitters[k])) {
      box->seed = Rng::mix(settings.seed, k);
    }
  }
  if (!framesDir.empty() && scene.output.particles_vtk_fps > 0) {
    settings.frames_directory = framesDir / ("particles_" + std::to_string(index));
    settings.frames_per_second = scene.output.particles_vtk_fps;
  }
  std::vector<drivers::SphBoundaryMesh> boundaries;
  if (spec.object_is_boundary) boundaries.push_back({"object", scene.object.load(), false});
  for (std::size_t k = 0; k < spec.boundaries.size(); ++k) {
    const SphBoundarySpec& b = spec.boundaries[k];
    boundaries.push_back({"boundary_" + std::to_string(k),
                          b.box ? sph::makeBoxMesh(b.box->aabb()) : b.shape.load(), b.container});
  }
  std::optional<TriangleMesh> stirrer;
  if (spec.stirrer) stirrer = spec.stirrer->load();
  try {
    return std::make_unique<drivers::SphDriver>(std::move(settings), std::move(boundaries),
                                                std::move(stirrer));
  } catch (const ConfigError& e) {
    throw ConfigError(scene.source.string() + ": /drivers/" + std::to_string(index) + ": " +
                      e.what());
  }
}

std::unique_ptr<drivers::MotionDriver> makeDriver(const Scene& scene, std::size_t index,
                                                  std::uint64_t seed,
                                                  const std::filesystem::path& framesDir,
                                                  FluidDrivers* fluids) {
  const DriverSpec& spec = scene.drivers[index];
  if (spec.type == "sph") {
    auto driver = makeSphDriver(scene, index, seed, framesDir);
    if (fluids) fluids->push_back(static_cast<const drivers::SphDriver*>(driver.get()));
    return driver;
  }
  if (spec.type == "skinned") {
    const std::string path = "/drivers/" + std::to_string(index);
    const std::string where = scene.source.string() + ": " + path;
    drivers::SkinnedDriverSettings settings = skinnedDriverSettings(spec);
    settings.seed = Rng::mix(seed, 100 + index);
    // Rigs are placed from the object; files need no object, so skip loading it for them.
    const TriangleMesh object = spec.skinned.rig.empty() ? TriangleMesh{} : scene.object.load();
    drivers::SkinnedModel model = skinnedModel(spec, object, where);
    try {
      return std::make_unique<drivers::SkinnedMeshDriver>(std::move(model), settings, path);
    } catch (const ConfigError& e) {
      throw ConfigError(scene.source.string() + ": " + e.what());
    } catch (const DataError& e) {
      throw DataError(where + ": " + e.what());
    }
  }
  if (spec.type == "rigid") {
    drivers::RigidDriverSettings settings;
    settings.particle_count = spec.particle_count;
    settings.seed = Rng::mix(seed, 100 + index);
    settings.keyframes = rigidKeyframes(spec.keyframes);
    try {
      settings.validate("/drivers/" + std::to_string(index));
    } catch (const ConfigError& e) {
      throw ConfigError(scene.source.string() + ": " + e.what());
    }
    return std::make_unique<drivers::RigidDriver>(spec.shape.load(), settings);
  }
  drivers::ReplaySettings settings;
  settings.time_offset_seconds = spec.time_offset_seconds;
  return std::make_unique<drivers::ReplayDriver>(spec.file, settings);
}

/// Trajectory polylines from the samples: one line per particle and contiguous frame run.
void writeTrajectories(const std::filesystem::path& path, const landscape::Recorder& recorder) {
  const auto& samples = recorder.samples();
  std::vector<std::uint32_t> order(samples.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = static_cast<std::uint32_t>(i);
  std::sort(order.begin(), order.end(), [&](std::uint32_t a, std::uint32_t b) {
    return samples[a].particle != samples[b].particle ? samples[a].particle < samples[b].particle
                                                      : samples[a].frame < samples[b].frame;
  });
  std::vector<Vec3f> points;
  std::vector<std::uint32_t> offsets{0};
  vtk::Field velocity{"velocity", 3, {}}, time{"time", 1, {}}, line{"trajectory", 1, {}};
  points.reserve(order.size());
  for (std::size_t n = 0; n < order.size(); ++n) {
    const auto& s = samples[order[n]];
    if (n > 0) {
      const auto& prev = samples[order[n - 1]];
      if (prev.particle != s.particle || prev.frame + 1 != s.frame) {
        offsets.push_back(static_cast<std::uint32_t>(points.size()));
      }
    }
    points.push_back(s.position);
    velocity.values.insert(velocity.values.end(), {s.velocity.x(), s.velocity.y(), s.velocity.z()});
    time.values.push_back(static_cast<float>(recorder.frameTimes()[s.frame]));
  }
  if (!points.empty()) offsets.push_back(static_cast<std::uint32_t>(points.size()));
  for (std::size_t k = 0; k + 1 < offsets.size(); ++k) line.values.push_back(static_cast<float>(k));
  vtk::writePolylines(path, points, offsets, {velocity, time}, {line});
}

void writeSensors(const std::filesystem::path& path, const landscape::Recorder& recorder) {
  const auto& sensors = recorder.field().sensors();
  std::vector<Aabb> boxes;
  vtk::Field level{"level", 1, {}}, size{"size", 1, {}}, count{"samples", 1, {}};
  std::vector<float> perSensor(sensors.size(), 0.f);
  for (const auto& s : recorder.samples()) perSensor[s.sensor] += 1.f;
  for (std::size_t i = 0; i < sensors.size(); ++i) {
    boxes.push_back(sensors[i].box);
    level.values.push_back(static_cast<float>(sensors[i].level));
    size.values.push_back(sensors[i].size());
  }
  count.values = perSensor;
  vtk::writeBoxes(path, boxes, {level, size, count});
}

landscape::InteractionSpace makeSpace(const Scene& scene, const TriangleMesh& object) {
  landscape::InteractionSpace space;
  if (scene.interaction_space.min) {
    const auto& lo = *scene.interaction_space.min;
    const auto& hi = *scene.interaction_space.max;
    space.box =
        Aabb(Vec3f(lo[0], lo[1], lo[2]).cast<float>(), Vec3f(hi[0], hi[1], hi[2]).cast<float>());
  } else {
    space = landscape::InteractionSpace::around(object.bounds(),
                                                static_cast<float>(scene.interaction_space.margin));
  }
  space.validate(scene.source.string() + ": /interaction_space");
  return space;
}

std::unique_ptr<drivers::MotionDriver> buildDrivers(const Scene& scene, std::uint64_t seed,
                                                    const std::filesystem::path& framesDir,
                                                    FluidDrivers* fluids) {
  if (scene.drivers.size() == 1) return makeDriver(scene, 0, seed, framesDir, fluids);
  auto composite = std::make_unique<drivers::CompositeDriver>();
  for (std::size_t i = 0; i < scene.drivers.size(); ++i) {
    composite->add(makeDriver(scene, i, seed, framesDir, fluids));
  }
  return composite;
}

nlohmann::json fluidReport(const FluidDrivers& fluids) {
  nlohmann::json out = nlohmann::json::array();
  for (const drivers::SphDriver* d : fluids) {
    const auto& flow = d->flow();
    out.push_back({{"fluid_particles", d->solver().particleCount()},
                   {"boundary_particles", d->solver().boundaryPositions().size()},
                   {"steps", d->solver().stepCount()},
                   {"emitted", flow.emittedCount()},
                   {"deleted", flow.deleted().total()},
                   {"tracked", d->particles().size()},
                   {"frames_vtk", d->framesWritten()}});
  }
  return out;
}

}  // namespace

std::unique_ptr<drivers::MotionDriver> makeDrivers(const Scene& scene, std::uint64_t seed) {
  return buildDrivers(scene, seed, {}, nullptr);
}

void capture(drivers::MotionDriver& driver, landscape::Recorder& recorder,
             const landscape::CaptureSettings& settings, const ProgressFn& progress) {
  // Frame k is at k * dt exactly (no accumulated rounding); the drivers advance by the
  // difference, which is dt up to rounding.
  const auto frames =
      static_cast<std::size_t>(std::floor(settings.duration_seconds / settings.dt_seconds + 1e-9));
  recorder.record(0.0, driver.particles());
  for (std::size_t k = 1; k <= frames && !driver.finished(); ++k) {
    const double t = static_cast<double>(k) * settings.dt_seconds;
    driver.advance(t - driver.timeSeconds());
    recorder.record(t, driver.particles());
    report(progress, "capture", static_cast<double>(k) / static_cast<double>(frames));
  }
  report(progress, "capture", 1.0);  // also when the driver finished early
}

RunResult runScene(const Scene& scene, const RunOptions& options) {
  const std::uint64_t seed = options.seed.value_or(scene.seed);
  RunResult result;

  auto start = Clock::now();
  report(options.progress, "sensors", 0.0);
  const TriangleMesh object = scene.object.load();
  const landscape::InteractionSpace space = makeSpace(scene, object);
  // Shared so that keep_fields can hand the sensors to the caller without a copy.
  const auto fieldPtr = std::make_shared<const landscape::SensorField>(
      landscape::SensorField::build(object, space, scene.sensors, Rng::mix(seed, 1)));
  const landscape::SensorField& field = *fieldPtr;
  const SurfaceQuery surface(object);
  report(options.progress, "sensors", 1.0);
  result.timings.sensors = secondsSince(start);

  start = Clock::now();
  FluidDrivers fluids;
  const bool frames = options.write_visuals && !options.output_dir.empty();
  auto driver =
      buildDrivers(scene, seed, frames ? options.output_dir : std::filesystem::path(), &fluids);
  landscape::Recorder recorder(field, scene.capture.max_samples);
  capture(*driver, recorder, scene.capture, options.progress);
  result.timings.capture = secondsSince(start);
  result.samples = recorder.samples().size();
  result.recorder_bytes = recorder.memoryBytes();

  start = Clock::now();
  const bool visuals = options.write_visuals && !options.output_dir.empty();
  landscape::EncodeResult encoded = landscape::encode(
      recorder, surface, scene.encoder, (visuals && scene.output.fields_vdb) || options.keep_fields,
      options.progress);
  landscape::Signature& sig = encoded.signature;
  sig.scene_name = scene.name;
  sig.scene_hash = scene.hash;
  sig.seed = seed;
  sig.settings.sample_distance = scene.sensors.sample_distance;
  sig.settings.capture_dt_seconds = scene.capture.dt_seconds;
  sig.stats.particles = recorder.distinctParticles();
  result.timings.encode = secondsSince(start);

  if (!options.output_dir.empty()) {
    start = Clock::now();
    const auto& dir = options.output_dir;
    report(options.progress, "write", 0.0);
    landscape::writeSignatureJson(dir / "signature.sig.json", sig);
    landscape::writeSignatureBinary(dir / "signature.sig", sig);
    if (visuals) {
      landscape::writeSignatureSvg(dir / "signature.svg", sig);
      if (scene.output.object_vtk) vtk::writeMesh(dir / "object.vtk", object);
      if (scene.output.sensors_vtk) writeSensors(dir / "sensors.vtk", recorder);
      if (scene.output.trajectories_vtk) writeTrajectories(dir / "trajectories.vtk", recorder);
      if (scene.output.fields_vdb) {
        landscape::writeFieldsVdb(dir / "fields.vdb", field, encoded.fields,
                                  scene.encoder.field_resolution);
      }
      if (scene.output.sensor_index_vdb) field.writeVdb(dir / "sensor_index.vdb");
    }
    result.timings.write = secondsSince(start);
    const nlohmann::json run = {{"scene", scene.source.string()},
                                {"seed", seed},
                                {"threads", tbb::global_control::active_value(
                                                tbb::global_control::max_allowed_parallelism)},
                                {"sensors", field.sensors().size()},
                                {"surface_samples", field.surfaceSamples().size()},
                                {"frames", recorder.frameTimes().size()},
                                {"samples", result.samples},
                                {"recorder_bytes", result.recorder_bytes},
                                {"fluid", fluidReport(fluids)},
                                {"timings_seconds",
                                 {{"sensors", result.timings.sensors},
                                  {"capture", result.timings.capture},
                                  {"encode", result.timings.encode},
                                  {"write", result.timings.write}}}};
    writeTextAtomically(dir / "run.json", run.dump(2) + "\n");
    report(options.progress, "write", 1.0);
  }
  if (options.keep_fields) {
    result.fields = std::move(encoded.fields);
    result.sensor_field = fieldPtr;
    result.object = object;
  }
  result.signature = std::move(sig);
  return result;
}

}  // namespace il::scenes
