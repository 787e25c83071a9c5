#pragma once
/// @file
/// @brief Runs a scene end to end: sensors, drivers, capture, encoding, output files.

#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>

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
  /// Also return the full-capture cell fields, the sensors and the placed object in
  /// RunResult (saliency, correspondence).
  bool keep_fields = false;
  ProgressFn progress;
};

struct RunResult {
  landscape::Signature signature;
  std::size_t samples = 0;
  std::size_t recorder_bytes = 0;
  RunTimings timings;
  /// Filled only with RunOptions::keep_fields: per active sensor, its full-capture cells
  /// (landscape::EncodeResult::fields), the sensors they index and the placed object mesh.
  std::vector<landscape::SensorCellData> fields;
  std::shared_ptr<const landscape::SensorField> sensor_field;
  TriangleMesh object;
};

/// Builds the scene's drivers (a CompositeDriver when there are several), seeded from `seed`.
std::unique_ptr<drivers::MotionDriver> makeDrivers(const Scene& scene, std::uint64_t seed);

/// @brief Builds the scene's drivers and runs them through runPipeline() with the scene's
/// name, hash and seed as the signature's identity, then writes, under `options.output_dir`:
/// signature.sig.json, signature.sig, run.json (timings; the only non-deterministic file)
/// and, when asked, signature.svg, object.vtk, sensors.vtk, trajectories.vtk, fields.vdb,
/// sensor_index.vdb.
RunResult runScene(const Scene& scene, const RunOptions& options);

}  // namespace il::scenes
