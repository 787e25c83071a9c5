#pragma once
/// @file
/// @brief The JSON scene format: what is observed, what moves, how it is captured.
///
/// Keys are the struct field names below; unknown keys and ill-typed values are errors that
/// name the file and the JSON path (e.g. `scene.json: /drivers/0/keyframes/2/time_seconds
/// must be a number`). Relative paths are resolved against the scene file's folder. The
/// full key reference with an example is docs/scene_format.md.

#include <array>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "core/mesh.h"
#include "drivers/sph_driver.h"
#include "landscape/encoder.h"
#include "landscape/recorder.h"
#include "landscape/sensor_field.h"

namespace il::scenes {

/// Rotation about x, then y, then z (extrinsic), angles in degrees.
Quatf rotationFromDegrees(const std::array<double, 3>& deg);

/// Placement of a mesh: scale, then rotate (x, then y, then z, degrees), then translate.
struct TransformSpec {
  std::array<double, 3> translate{0, 0, 0};
  std::array<double, 3> rotate_deg{0, 0, 0};
  double scale = 1.0;

  Affine3f matrix() const;
};

/// A mesh reference: a file (OBJ, PLY, OFF, STL) or "builtin:<name>".
struct MeshSpec {
  std::string mesh;
  /// Unit of the file's coordinates: "m", "cm", "mm", "in", "ft" (scales into metres).
  std::string units = "m";
  TransformSpec transform;
  std::filesystem::path resolved;  ///< absolute file path (empty for builtins)

  /// Loads, converts units, applies the transform, validates.
  /// @throw IoError / DataError / ConfigError naming the file or key.
  TriangleMesh load() const;
};

struct KeyframeSpec {
  double time_seconds = 0.0;
  std::array<double, 3> translate{0, 0, 0};
  std::array<double, 3> rotate_deg{0, 0, 0};
};

/// Keyframes as the rigid driver takes them (rotations from degrees).
std::vector<drivers::RigidKeyframe> rigidKeyframes(const std::vector<KeyframeSpec>& keys);

/// A boundary mesh of an SPH driver.
struct SphBoundarySpec {
  MeshSpec shape;  ///< JSON: mesh, units, transform
  /// JSON `box`: {min, max} instead of a mesh, a closed box (a tank: set container).
  std::optional<sph::RegionBox> box;
  bool container = false;  ///< the fluid is inside this closed mesh (a tank)
};

/// One motion driver. `type` selects which fields apply.
struct DriverSpec {
  std::string type;  ///< "rigid", "replay" or "sph"
  // rigid
  MeshSpec shape;  ///< the moving mesh (JSON: mesh, units, transform at the driver level)
  std::size_t particle_count = 2000;
  std::vector<KeyframeSpec> keyframes;
  // replay
  std::filesystem::path file;
  double time_offset_seconds = 0.0;
  // sph: solver, fluid, emitters, sinks, tunnel and stirrer keyframes (keys = field names);
  // meshes are loaded by the runner. Seeds are derived from the scene seed by the runner.
  drivers::SphDriverSettings sph;
  std::vector<SphBoundarySpec> boundaries;
  bool object_is_boundary = true;  ///< the observed object is a solid wall of the fluid
  std::optional<MeshSpec> stirrer;
};

/// Where sensors observe: object bounds plus margin, or an explicit box.
struct InteractionSpaceSpec {
  double margin = 1.0;
  std::optional<std::array<double, 3>> min, max;
};

/// Which files a run writes besides the signature.
struct OutputSpec {
  bool object_vtk = true;
  bool sensors_vtk = true;
  bool trajectories_vtk = true;
  bool fields_vdb = true;
  bool sensor_index_vdb = true;
  /// Fluid frames (VTK) per second of each sph driver, under particles_<driver>/; 0 = none.
  double particles_vtk_fps = 0.0;
};

struct Scene {
  std::string name;
  std::uint64_t seed = 1;
  MeshSpec object;
  InteractionSpaceSpec interaction_space;
  std::vector<DriverSpec> drivers;
  landscape::CaptureSettings capture;
  landscape::SensorSettings sensors;
  landscape::EncoderSettings encoder;
  OutputSpec output;

  std::filesystem::path source;  ///< the scene file
  /// FNV-1a over the canonical scene JSON and the bytes of every referenced file.
  std::string hash;
};

/// @brief Parses and validates a scene file.
/// @throw IoError (missing/unreadable file, bad JSON), ConfigError (schema).
Scene loadScene(const std::filesystem::path& path);
/// Same from JSON text; `source` names the file for messages and resolves relative paths.
Scene parseScene(const std::string& text, const std::filesystem::path& source);

/// Folder of the built-in scene library.
std::filesystem::path sceneLibraryDir();
/// Resolves a scene argument: an existing path, or a library scene name ("sweep_chair").
std::filesystem::path resolveScenePath(const std::string& nameOrPath);

}  // namespace il::scenes
