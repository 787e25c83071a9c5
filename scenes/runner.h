#pragma once
/// @file
/// @brief Runs a scene end to end: sensors, drivers, capture, encoding, output files.

#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "il/core/closest_point.h"
#include "il/core/progress.h"
#include "il/drivers/motion_driver.h"
#include "il/scenes/pipeline.h"
#include "il/scenes/scene.h"

namespace il::scenes {

struct RunOptions {
  std::filesystem::path output_dir;   ///< empty: write nothing
  std::optional<std::uint64_t> seed;  ///< overrides the scene's seed
  bool write_visuals = true;          ///< VTK / VDB files as the scene's `output` says
  /// preview.png also when write_visuals is off (dataset items get one each, for browsing:
  /// deterministic, 30-100 kB, ~0.04 s); with the visuals it follows output.preview_png.
  bool write_preview = false;
  /// Also return the full-capture cell fields, the sensors and the placed object in
  /// RunResult (saliency, correspondence).
  bool keep_fields = false;
  ProgressFn progress;
  /// Called with each of sceneWarnings() before the capture starts (they are also in
  /// RunResult::warnings).
  std::function<void(const std::string&)> warn;
};

struct RunResult {
  landscape::Signature signature;
  std::size_t samples = 0;
  std::size_t recorder_bytes = 0;
  RunTimings timings;
  std::vector<std::string> warnings;  ///< sceneWarnings() of the run's scene
  /// Filled only with RunOptions::keep_fields: per active sensor, its full-capture cells
  /// (landscape::EncodeResult::fields), the sensors they index and the placed object mesh.
  std::vector<landscape::SensorCellData> fields;
  std::shared_ptr<const landscape::SensorField> sensor_field;
  TriangleMesh object;
};

/// What one of a scene's drivers holds at t = 0.
struct DriverPlan {
  std::string kind;
  std::size_t motion_particles = 0;
  /// SPH drivers: the solver's particles, the bytes its arrays hold now, and the memory
  /// budget's estimate of a run's peak (sph/memory_budget.h).
  std::size_t fluid_particles = 0, boundary_particles = 0;
  /// Particles the emitters and the tunnel inlet add over the capture at their nominal
  /// rates (before sinks, lifetimes and outlets delete any).
  double inflow_particles = 0;
  double solver_bytes = 0;
  /// The budget's peak estimate for the t = 0 fluid plus every inflowing particle: an upper
  /// bound wherever fluid is also deleted.
  double peak_bytes_estimate = 0;
};

/// @brief What running a scene would set up, found by setting it up without capturing:
/// the scene validated, the object loaded and placed, the sensors built, every driver
/// constructed (SPH fluid filled). Nothing is written.
struct ScenePlan {
  Aabb interaction_space;
  std::size_t object_vertices = 0, object_triangles = 0;
  std::size_t sensors = 0, surface_samples = 0;
  std::size_t frames = 0;  ///< capture frames, t = 0 included (fewer if a driver finishes)
  std::vector<DriverPlan> drivers;
  /// Recorder memory if every motion particle were inside the space at every frame.
  double sample_bytes_bound = 0;
  std::vector<std::string> warnings;  ///< sceneWarnings()
};
ScenePlan planScene(const Scene& scene, std::optional<std::uint64_t> seed = std::nullopt);

/// @brief What in a scene is likely to give a poor result without stopping it, one line
/// each (empty when nothing): walls of an SPH driver's meshes (the placed `object` when it
/// is a boundary, boundary meshes) thinner than the fluid particles' diameter 2r (less 5 %)
/// over at least 2 % of their closed surface (measureThinWalls, core/mesh_probes.h). The fluid's
/// boundary samples then sit closer than the solver resolves: docs/objects.md, "Thin walls".
std::vector<std::string> sceneWarnings(const Scene& scene, const TriangleMesh& object);

/// Builds the scene's drivers (a CompositeDriver when there are several) for a run with
/// seed `seed` (drawn from Scene::driverSeedFor(seed)).
std::unique_ptr<drivers::MotionDriver> makeDrivers(const Scene& scene, std::uint64_t seed);

/// @brief Builds the scene's drivers and runs them through runPipeline() with the scene's
/// name, hash and seed as the signature's identity, then writes, under `options.output_dir`:
/// signature.sig.json, signature.sig, run.json (timings; the only non-deterministic file)
/// and, when asked, signature.svg, object.vtk, sensors.vtk, trajectories.vtk, fields.vdb,
/// sensor_index.vdb.
RunResult runScene(const Scene& scene, const RunOptions& options);

}  // namespace il::scenes
