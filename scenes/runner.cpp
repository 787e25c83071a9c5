#include "il/scenes/runner.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <optional>
#include <sstream>

#include <tbb/global_control.h>
#include <nlohmann/json.hpp>

#include "il/analysis/preview.h"
#include "il/analysis/signature_plot.h"
#include "il/core/atomic_file.h"
#include "il/core/error.h"
#include "il/core/mesh_probes.h"
#include "il/core/png.h"
#include "il/core/random.h"
#include "il/core/vtk.h"
#include "il/drivers/composite_driver.h"
#include "il/drivers/replay_driver.h"
#include "il/drivers/rigid_driver.h"
#include "il/drivers/skinned_driver.h"
#include "il/drivers/sph_driver.h"
#include "il/landscape/field_export.h"
#include "il/landscape/signature_io.h"
#include "il/scenes/driver_frames.h"
#include "il/scenes/run_output.h"
#include "il/sph/memory_budget.h"

namespace il::scenes {
namespace {

using Clock = std::chrono::steady_clock;

double secondsSince(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

/// Where the runner keeps the fluid drivers it built, for run.json.
using FluidDrivers = std::vector<const drivers::SphDriver*>;

/// What every driver of a run is built from.
struct DriverInputs {
  const Scene& scene;
  const TriangleMesh& object;        ///< the placed scene object
  std::uint64_t seed;                ///< the drivers' base seed (Scene::driverSeedFor)
  std::filesystem::path frames_dir;  ///< empty: no visual frames
};

std::unique_ptr<drivers::MotionDriver> makeSphDriver(const DriverInputs& in, std::size_t index) {
  const Scene& scene = in.scene;
  const std::filesystem::path& framesDir = in.frames_dir;
  const DriverSpec& spec = scene.drivers[index];
  drivers::SphDriverSettings settings = spec.sph;
  settings.seed = driverSeed(in.seed, index);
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
  if (spec.object_is_boundary) boundaries.push_back({"object", in.object, false});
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
    // The driver names its own fields from "/driver"; in the scene that is /drivers/<index>.
    const std::string what = e.what(), here = "/drivers/" + std::to_string(index);
    throw ConfigError(scene.source.string() + ": " +
                      (what.starts_with("/driver/") ? here + what.substr(7) : here + ": " + what));
  }
}

/// "0.0061 m": three significant digits are what a wall's thickness is known to.
std::string metres(double v) {
  std::ostringstream os;
  os.precision(3);
  os << v << " m";
  return os.str();
}

std::unique_ptr<drivers::MotionDriver> makeDriver(const DriverInputs& in, std::size_t index,
                                                  FluidDrivers* fluids) {
  const Scene& scene = in.scene;
  const DriverSpec& spec = scene.drivers[index];
  const std::string path = "/drivers/" + std::to_string(index);
  if (spec.custom) {
    DriverBuildContext context;
    context.seed = driverSeed(in.seed, index);
    context.object = &in.object;
    if (!in.frames_dir.empty() && scene.output.particles_vtk_fps > 0) {
      context.frames_dir = in.frames_dir / ("particles_" + std::to_string(index));
      context.frames_per_second = scene.output.particles_vtk_fps;
    }
    context.where = scene.source.string() + ": " + path;
    auto driver = spec.custom(context);
    if (!driver)
      throw ConfigError(context.where + ": driver type '" + spec.type + "' built no driver");
    return driver;
  }
  if (spec.type == "sph") {
    auto driver = makeSphDriver(in, index);
    if (fluids) fluids->push_back(static_cast<const drivers::SphDriver*>(driver.get()));
    return driver;
  }
  if (spec.type == "skinned") {
    const std::string where = scene.source.string() + ": " + path;
    drivers::SkinnedModel model = skinnedModel(spec, in.object, where);
    drivers::SkinnedDriverSettings settings = skinnedDriverSettings(spec, &model);
    settings.seed = spec.particle_seed.value_or(driverSeed(in.seed, index));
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
    settings.seed = spec.particle_seed.value_or(driverSeed(in.seed, index));
    settings.keyframes = rigidKeyframes(spec.keyframes);
    try {
      settings.validate(path);
    } catch (const ConfigError& e) {
      throw ConfigError(scene.source.string() + ": " + e.what());
    }
    return std::make_unique<drivers::RigidDriver>(spec.shape.load(), settings);
  }
  drivers::ReplaySettings settings;
  settings.time_offset_seconds = spec.time_offset_seconds;
  return std::make_unique<drivers::ReplayDriver>(spec.file, settings);
}

/// The samples as trajectories: sample indices sorted by particle then frame, cut into
/// runs [offsets[k], offsets[k + 1]) wherever a particle's frames are not consecutive.
struct Trajectories {
  std::vector<std::uint32_t> order;
  std::vector<std::uint32_t> offsets{0};
};

Trajectories groupTrajectories(const landscape::Recorder& recorder) {
  const auto& samples = recorder.samples();
  Trajectories t;
  t.order.resize(samples.size());
  for (std::size_t i = 0; i < t.order.size(); ++i) t.order[i] = static_cast<std::uint32_t>(i);
  std::sort(t.order.begin(), t.order.end(), [&](std::uint32_t a, std::uint32_t b) {
    return samples[a].particle != samples[b].particle ? samples[a].particle < samples[b].particle
                                                      : samples[a].frame < samples[b].frame;
  });
  for (std::size_t n = 1; n < t.order.size(); ++n) {
    const auto &prev = samples[t.order[n - 1]], &s = samples[t.order[n]];
    if (prev.particle != s.particle || prev.frame + 1 != s.frame)
      t.offsets.push_back(static_cast<std::uint32_t>(n));
  }
  if (!t.order.empty()) t.offsets.push_back(static_cast<std::uint32_t>(t.order.size()));
  return t;
}

std::vector<float> samplesPerSensor(const landscape::Recorder& recorder) {
  std::vector<float> perSensor(recorder.field().sensors().size(), 0.f);
  for (const auto& s : recorder.samples()) perSensor[s.sensor] += 1.f;
  return perSensor;
}

/// Trajectory polylines from the samples: one line per particle and contiguous frame run.
void writeTrajectories(const std::filesystem::path& path, const landscape::Recorder& recorder) {
  const auto& samples = recorder.samples();
  const Trajectories t = groupTrajectories(recorder);
  std::vector<Vec3f> points;
  vtk::Field velocity{"velocity", 3, {}}, time{"time", 1, {}}, line{"trajectory", 1, {}};
  points.reserve(t.order.size());
  for (const std::uint32_t i : t.order) {
    const auto& s = samples[i];
    points.push_back(s.position);
    velocity.values.insert(velocity.values.end(), {s.velocity.x(), s.velocity.y(), s.velocity.z()});
    time.values.push_back(static_cast<float>(recorder.frameTimes()[s.frame]));
  }
  for (std::size_t k = 0; k + 1 < t.offsets.size(); ++k)
    line.values.push_back(static_cast<float>(k));
  vtk::writePolylines(path, points, t.offsets, {velocity, time}, {line});
}

void writeSensors(const std::filesystem::path& path, const landscape::Recorder& recorder) {
  const auto& sensors = recorder.field().sensors();
  std::vector<Aabb> boxes;
  vtk::Field level{"level", 1, {}}, size{"size", 1, {}}, count{"samples", 1, {}};
  for (std::size_t i = 0; i < sensors.size(); ++i) {
    boxes.push_back(sensors[i].box);
    level.values.push_back(static_cast<float>(sensors[i].level));
    size.values.push_back(sensors[i].size());
  }
  count.values = samplesPerSensor(recorder);
  vtk::writeBoxes(path, boxes, {level, size, count});
}

/// preview.png: the object, the sensors that saw motion and up to kPreviewPaths of the
/// trajectories (every k-th run, so the sample spans the whole motion).
void writePreview(const std::filesystem::path& path, const TriangleMesh& object,
                  const landscape::Recorder& recorder) {
  constexpr std::size_t kPreviewPaths = 200;
  analysis::PreviewInput in;
  in.object = &object;
  const std::vector<float> perSensor = samplesPerSensor(recorder);
  const auto& sensors = recorder.field().sensors();
  for (std::size_t i = 0; i < sensors.size(); ++i)
    if (perSensor[i] > 0.f) {
      in.sensorCentres.push_back(sensors[i].center());
      in.sensorSamples.push_back(perSensor[i]);
    }
  const auto& samples = recorder.samples();
  const Trajectories t = groupTrajectories(recorder);
  const std::size_t runs = t.offsets.size() - 1;
  const std::size_t stride = std::max<std::size_t>(1, (runs + kPreviewPaths - 1) / kPreviewPaths);
  for (std::size_t k = 0; k < runs; k += stride) {
    if (t.offsets[k + 1] - t.offsets[k] < 2) continue;
    auto& path = in.paths.emplace_back();
    auto& speed = in.speeds.emplace_back();
    for (std::uint32_t n = t.offsets[k]; n < t.offsets[k + 1]; ++n) {
      path.push_back(samples[t.order[n]].position);
      speed.push_back(samples[t.order[n]].velocity.norm());
    }
  }
  writePng(path, analysis::renderPreview(in));
}

std::unique_ptr<drivers::MotionDriver> buildDrivers(const DriverInputs& in, FluidDrivers* fluids) {
  if (in.scene.drivers.size() == 1) return makeDriver(in, 0, fluids);
  auto composite = std::make_unique<drivers::CompositeDriver>();
  for (std::size_t i = 0; i < in.scene.drivers.size(); ++i) {
    composite->add(makeDriver(in, i, fluids));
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

std::vector<std::string> sceneWarnings(const Scene& scene, const TriangleMesh& object) {
  constexpr double kWarnFraction = 0.02;
  std::vector<std::string> out;
  for (std::size_t d = 0; d < scene.drivers.size(); ++d) {
    const DriverSpec& spec = scene.drivers[d];
    if (spec.type != "sph") continue;
    const double diameter = 2.0 * spec.sph.solver.particle_radius;
    const std::string where = scene.source.string() + ": /drivers/" + std::to_string(d);
    const auto check = [&](const TriangleMesh& mesh, const std::string& what) {
      // 5 % under 2r: walls built at exactly 2r (the pouring families) pass.
      const ThinWalls thin = measureThinWalls(mesh, 0.95 * diameter);
      if (thin.thin_fraction < kWarnFraction) return;
      std::ostringstream os;
      os << where << ": " << what
         << " is thinner than the fluid particles' diameter 2r = " << metres(diameter) << " over "
         << int(std::lround(100.0 * thin.thin_fraction)) << " % of its surface (median "
         << metres(thin.median_thin_thickness)
         << " there): the SPH boundary does not resolve such walls (thicken them, keep the "
            "file's size with fit none, or lower solver/particle_radius)";
      out.push_back(os.str());
    };
    if (spec.object_is_boundary) check(object, "the object's wall");
    for (std::size_t k = 0; k < spec.boundaries.size(); ++k) {
      const SphBoundarySpec& b = spec.boundaries[k];
      if (!b.box) check(b.shape.load(), "boundaries/" + std::to_string(k) + "'s wall");
    }
  }
  return out;
}

std::unique_ptr<drivers::MotionDriver> makeDrivers(const Scene& scene, std::uint64_t seed) {
  const TriangleMesh object = scene.object.load();
  return buildDrivers({scene, object, scene.driverSeedFor(seed), {}}, nullptr);
}

ScenePlan planScene(const Scene& scene, std::optional<std::uint64_t> seed) {
  const std::uint64_t runSeed = seed.value_or(scene.seed);
  const TriangleMesh object = scene.object.load();
  const landscape::InteractionSpace space =
      scene.interaction_space.resolve(object, scene.source.string() + ": /interaction_space");
  FluidDrivers fluids;
  const auto root = buildDrivers({scene, object, scene.driverSeedFor(runSeed), {}}, &fluids);
  const auto sensors = buildSensorField(object, scene.landscapeSettings(), runSeed);

  ScenePlan plan;
  plan.interaction_space = space.box;
  plan.object_vertices = object.vertexCount();
  plan.object_triangles = object.triangleCount();
  plan.sensors = sensors->sensors().size();
  plan.surface_samples = sensors->surfaceSamples().size();
  plan.frames = scene.capture.steps() + 1;
  std::size_t motion = 0;
  for (const drivers::MotionDriver* d : drivers::driversOf(*root)) {
    DriverPlan p;
    p.kind = d->kind();
    p.motion_particles = d->particles().size();
    if (const auto* fluid = dynamic_cast<const drivers::SphDriver*>(d)) {
      const sph::Solver& s = fluid->solver();
      p.fluid_particles = s.particleCount();
      p.boundary_particles = s.boundaryPositions().size();
      const sph::Solver::MemoryUsage m = s.memoryUsage();
      p.solver_bytes = double(m.fluidBytes + m.boundaryBytes + m.neighborBytes);
      const double duration = scene.capture.duration_seconds;
      for (const auto& e : fluid->flow().emitters()) {
        const double from = std::min(e->timing().start_seconds, duration);
        const double to = std::min(e->timing().stop_seconds, duration);
        p.inflow_particles += e->particlesPerSecond() * std::max(0.0, to - from);
      }
      if (const sph::WindTunnel* tunnel = fluid->flow().windTunnel()) {
        p.inflow_particles += tunnel->particlesPerSecond() * duration;
      }
      p.peak_bytes_estimate =
          sph::estimateMemory(s.settings(), double(p.fluid_particles) + p.inflow_particles,
                              double(p.boundary_particles))
              .bytes;
    }
    motion += p.motion_particles;
    plan.drivers.push_back(std::move(p));
  }
  plan.sample_bytes_bound =
      double(plan.frames) * double(motion) * double(sizeof(landscape::TrajectorySample));
  plan.warnings = sceneWarnings(scene, object);
  return plan;
}

RunResult runScene(const Scene& scene, const RunOptions& options) {
  const std::uint64_t seed = options.seed.value_or(scene.seed);
  const bool visuals = options.write_visuals && !options.output_dir.empty();
  RunResult result;
  // Checked before anything runs; the files go to its staging folder until the run is done.
  std::optional<RunOutput> output;
  if (!options.output_dir.empty()) output.emplace(options.output_dir);
  const std::filesystem::path dir = output ? output->staging() : std::filesystem::path();

  const TriangleMesh object = scene.object.load();
  result.warnings = sceneWarnings(scene, object);
  if (options.warn) {
    for (const std::string& w : result.warnings) options.warn(w);
  }
  FluidDrivers fluids;
  auto driver = buildDrivers(
      {scene, object, scene.driverSeedFor(seed), visuals ? dir : std::filesystem::path()}, &fluids);
  PipelineOptions pipelineOptions;
  pipelineOptions.keep_fields =
      (visuals && (scene.output.fields_vdb || scene.output.fields_vtk)) || options.keep_fields;
  pipelineOptions.progress = options.progress;
  std::optional<DriverFrames> frames;
  if (visuals && scene.output.particles_vtk_fps > 0) {
    frames.emplace(dir, scene.output.particles_vtk_fps, *driver);
    pipelineOptions.on_frame = [&frames](double t, const drivers::MotionDriver&) {
      frames->write(t);
    };
  }
  // Settings were checked at load; a space flat around this object is found here, named.
  scene.interaction_space.resolve(object, scene.source.string() + ": /interaction_space");
  auto namingScene = [&](const std::string& what) {
    return what.starts_with(scene.source.string()) ? what : scene.source.string() + ": " + what;
  };
  PipelineResult run;
  try {
    run = runPipeline(object, scene.landscapeSettings(), *driver, {scene.name, scene.hash, seed},
                      pipelineOptions);
  } catch (const RuntimeFailure& e) {  // a run that went wrong: say which scene
    throw RuntimeFailure(namingScene(e.what()));
  } catch (const ConfigError& e) {  // a set-up that cannot work (too few sensors)
    throw ConfigError(namingScene(e.what()));
  }
  const landscape::Recorder& recorder = *run.recorder;
  const landscape::SensorField& field = *run.sensor_field;
  const landscape::Signature& sig = run.signature;
  result.timings = run.timings;
  result.samples = recorder.samples().size();
  result.recorder_bytes = recorder.memoryBytes();

  if (output) {
    const auto start = Clock::now();
    report(options.progress, "write", 0.0);
    landscape::writeSignatureJson(dir / "signature.sig.json", sig);
    landscape::writeSignatureBinary(dir / "signature.sig", sig);
    if ((visuals || options.write_preview) && scene.output.preview_png)
      writePreview(dir / "preview.png", object, recorder);
    if (visuals) {
      analysis::writeSignatureSvg(dir / "signature.svg", sig);
      if (scene.output.object_vtk) vtk::writeMesh(dir / "object.vtk", object);
      if (scene.output.sensors_vtk) writeSensors(dir / "sensors.vtk", recorder);
      if (scene.output.trajectories_vtk) writeTrajectories(dir / "trajectories.vtk", recorder);
      if (scene.output.fields_vtk) {
        landscape::writeFieldsVtk(dir / "fields.vtk", field, run.fields,
                                  scene.encoder.field_resolution);
      }
      if (scene.output.fields_vdb) {
        landscape::writeFieldsVdb(dir / "fields.vdb", field, run.fields,
                                  scene.encoder.field_resolution);
      }
      if (scene.output.sensor_index_vdb) field.writeVdb(dir / "sensor_index.vdb");
    }
    result.timings.write = secondsSince(start);
    const nlohmann::json runJson = {{"scene", scene.source.string()},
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
    writeTextAtomically(dir / "run.json", runJson.dump(2) + "\n");
    output->publish();
    report(options.progress, "write", 1.0);
  }
  if (options.keep_fields) {
    result.fields = std::move(run.fields);
    result.sensor_field = run.sensor_field;
    result.object = object;
  }
  result.signature = std::move(run.signature);
  return result;
}

}  // namespace il::scenes
