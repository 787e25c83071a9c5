#pragma once
/// @file
/// @brief Driver types by name, for scene files: the built-in ones and those an embedding
/// program adds.
///
/// A registry is an ordinary object handed to loadScene() (and through it to runScene,
/// runDataset and the CLI entry point, runCli); there is no global one. A custom type
/// reads its own keys from the driver's JSON object when the scene is loaded, so that a
/// bad value is an error naming the file and JSON path before anything runs, and returns
/// a factory that the runner calls to build the driver. Example: examples/custom_driver.cpp.
///
/// ```cpp
/// il::scenes::DriverRegistry registry;
/// registry.add("vortex", [](il::scenes::ObjectReader& r, const il::scenes::DriverLoadContext&) {
///   VortexSettings s;
///   r.optional("angular_speed", s.angular_speed);
///   if (!(s.angular_speed > 0)) r.fail("angular_speed", "must be > 0");
///   return il::scenes::DriverFactory([s](const il::scenes::DriverBuildContext& ctx) {
///     return std::make_unique<VortexDriver>(s, ctx.seed);
///   });
/// });
/// il::scenes::Scene scene = il::scenes::loadScene("vortex_cup.json", registry);
/// ```

#include <cstdint>
#include <filesystem>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "il/core/mesh.h"
#include "il/drivers/motion_driver.h"
#include "il/scenes/json_reader.h"

namespace il::scenes {

/// What a custom driver's factory gets when the runner builds the driver.
struct DriverBuildContext {
  /// Seed of this driver, derived from the scene's driver seed (Scene::driverSeedFor) and
  /// the driver's index (the same stream built-in drivers use), so that it varies with
  /// datasets and `--seed` exactly where theirs does.
  std::uint64_t seed = 0;
  /// The observed object, placed in the world frame (after the scene's transform).
  const TriangleMesh* object = nullptr;
  /// Where the driver may write frames of its own for viewing (`particles_<index>/` under
  /// the run's output folder), or empty when the run writes no visual files.
  std::filesystem::path frames_dir;
  double frames_per_second = 0.0;  ///< the scene's output.particles_vtk_fps
  std::string where;               ///< "scene.json: /drivers/2", for messages
};

/// Builds one driver; called once per run of a scene (datasets call it once per item).
using DriverFactory =
    std::function<std::unique_ptr<drivers::MotionDriver>(const DriverBuildContext&)>;

/// What a custom type's reader gets when a scene is loaded.
struct DriverLoadContext {
  std::filesystem::path scene_dir;  ///< relative paths in the scene are relative to it
  /// Files the driver will read. Add them here so that they count in the scene's hash
  /// (the signature's scene identity), as built-in drivers' files do.
  std::vector<std::filesystem::path>* hashed_files = nullptr;
};

/// @brief Reads a driver object's keys (all but "type", which is consumed), validates them
/// and returns the factory. Report bad values with `reader.fail(key, what)`; keys left
/// unread are reported as unknown after it returns.
using DriverReader = std::function<DriverFactory(ObjectReader& reader, const DriverLoadContext&)>;

class DriverRegistry {
 public:
  /// The built-in types (see builtinTypes()) and no others.
  DriverRegistry() = default;

  /// The types scene files know without registration, parsed by loadScene itself:
  /// "rigid", "replay", "sph", "skinned".
  static const std::vector<std::string>& builtinTypes();

  /// @brief Adds a custom type.
  /// @throw ConfigError when `type` is empty, a built-in name or already added.
  DriverRegistry& add(const std::string& type, DriverReader reader);

  /// True for built-in and added types.
  bool has(std::string_view type) const;
  /// The reader of an added type, or nullptr (built-in types have none here).
  const DriverReader* find(std::string_view type) const;
  /// Every known type, built-in first, then added ones in name order (for messages).
  std::vector<std::string> types() const;

 private:
  std::map<std::string, DriverReader, std::less<>> custom_;
};

}  // namespace il::scenes
