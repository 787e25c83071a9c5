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

#include "il/core/mesh.h"
#include "il/drivers/procedural_rig.h"
#include "il/drivers/skinned_driver.h"
#include "il/drivers/sph_driver.h"
#include "il/landscape/encoder.h"
#include "il/landscape/recorder.h"
#include "il/landscape/sensor_field.h"
#include "il/scenes/driver_registry.h"
#include "il/scenes/pipeline.h"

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

/// @brief A "skinned" driver: a procedural rig performing an action, or an animation file
/// (DriverSpec::file) loaded with drivers::loadSkinnedModel. See docs/scene_format.md.
struct SkinnedSpec {
  std::string rig;     ///< "humanoid" or "hand"; empty when the driver names a file
  std::string action;  ///< sit_down, lie_down, walk (humanoid); side_grasp, top_grasp (hand)
  /// Derive the action's placement from the scene object (JSON `seat_from_object`,
  /// `surface_from_object`, `path_from_object` or `target_from_object`, by action).
  bool from_object = false;
  /// sit_down with seat_from_object: facing_deg was given, so no backrest is looked for.
  bool facing_given = false;
  drivers::SitDownAction sit_down;  ///< its speed_factor stays 1: the driver's applies
  drivers::LieDownAction lie_down;
  drivers::WalkAction walk;
  drivers::GraspAction grasp;
  std::string clip;            ///< file: clip name; empty: clip_index
  std::size_t clip_index = 0;  ///< file: clip index when no name is given
  /// file: unit of its coordinates (m, cm, mm, in, ft), or "auto": the file's own where its
  /// format records one (FBX), metres otherwise (glTF by specification; Collada, which
  /// Assimp converts).
  std::string units = "auto";
  /// file: its up axis ("x", "y" or "z"), turned onto the scene's +z before `transform`, or
  /// "auto": the file's own where its format records one (FBX), y otherwise (glTF by
  /// specification; Assimp turns Collada to +y up; BVH and .x are y up by convention).
  std::string up = "auto";
  TransformSpec transform;    ///< placement (world from model), after the unit scale
  double speed_factor = 1.0;  ///< animation time = start + speed_factor * driver time
  std::optional<double> start_seconds, end_seconds;  ///< played range (animation time)
  bool loop = false;
  bool bilateral = true;  ///< bilateral farthest point sampling of the motion particles
};

/// One motion driver. `type` selects which fields apply.
struct DriverSpec {
  std::string type;  ///< "rigid", "replay", "sph", "skinned" or a registered custom type
  /// Custom types: the factory their DriverReader returned when the scene was loaded.
  DriverFactory custom;
  // rigid
  MeshSpec shape;  ///< the moving mesh (JSON: mesh, units, transform at the driver level)
  std::size_t particle_count = 2000;
  /// rigid, skinned: seed of the motion-particle sample. Unset, it derives from the scene's
  /// driver seed (Scene::driverSeedFor, driverSeed); set, it is this driver's own.
  std::optional<std::uint64_t> particle_seed;
  std::vector<KeyframeSpec> keyframes;
  // replay, skinned (the animation file)
  std::filesystem::path file;
  double time_offset_seconds = 0.0;
  // sph: solver, fluid, emitters, sinks, tunnel and stirrer keyframes (keys = field names);
  // meshes are loaded by the runner. Seeds are derived from the scene seed by the runner.
  drivers::SphDriverSettings sph;
  std::vector<SphBoundarySpec> boundaries;
  bool object_is_boundary = true;  ///< the observed object is a solid wall of the fluid
  std::optional<MeshSpec> stirrer;
  // skinned (particle_count above applies too)
  SkinnedSpec skinned;
};

/// @brief Settings of a "skinned" driver (seed left at its default: the runner derives it).
/// `model` is the loaded character: "auto" units and up axis take its file frame; without
/// it (checking a scene before loading) they count as metres and y.
drivers::SkinnedDriverSettings skinnedDriverSettings(const DriverSpec& spec,
                                                     const drivers::SkinnedModel* model = nullptr);

/// @brief The character of a "skinned" driver: the rig with its action's clip, placed from
/// `object` (the scene object, world frame) where the spec says so, or the loaded file.
/// @param where file name and JSON path for messages, e.g. "scene.json: /drivers/1".
/// @throw ConfigError / DataError / IoError naming `where` (bad derived values, a surface
///        the object lacks, an unreadable file).
drivers::SkinnedModel skinnedModel(const DriverSpec& spec, const TriangleMesh& object,
                                   const std::string& where);

/// Which files a run writes besides the signature.
struct OutputSpec {
  bool object_vtk = true;
  bool sensors_vtk = true;
  bool trajectories_vtk = true;
  bool fields_vdb = true;
  /// fields.vtk: the same cells as voxels with cell fields, for ParaView.
  bool fields_vtk = true;
  bool sensor_index_vdb = true;
  /// preview.png: the object, the sensors that saw motion and a sample of trajectories.
  bool preview_png = true;
  /// Frames (VTK) per second of every driver, under particles_<driver>/; 0 = none.
  double particles_vtk_fps = 0.0;
};

struct Scene {
  std::string name;
  /// What the scene shows, for people (`landscape list` prints its first sentence).
  std::string description;
  std::uint64_t seed = 1;
  /// Base seed of the drivers' random choices (motion-particle samples, which fluid
  /// particles are tracked, emitter and inlet jitter). Unset (JSON `driver_seed` left out):
  /// the scene's `seed`, whatever the run's seed, so that every run of the scene and every
  /// item of a dataset meets the same interaction and a run seed redraws the sensors alone.
  /// JSON `driver_seed`: an integer, or "run" (driver_seed_from_run) for the run's seed.
  std::optional<std::uint64_t> driver_seed;
  bool driver_seed_from_run = false;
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

  /// The seed the drivers of a run with `runSeed` are drawn from (see driver_seed).
  std::uint64_t driverSeedFor(std::uint64_t runSeed) const {
    return driver_seed_from_run ? runSeed : driver_seed.value_or(seed);
  }

  /// The settings runPipeline takes (interaction_space, capture, sensors, encoder).
  LandscapeSettings landscapeSettings() const {
    return {interaction_space, sensors, capture, encoder};
  }
};

/// @brief Parses and validates a scene file.
/// @param drivers the driver types the scene may name (built-in ones only by default).
/// @throw IoError (missing/unreadable file, bad JSON), ConfigError (schema).
Scene loadScene(const std::filesystem::path& path, const DriverRegistry& drivers = {});
/// Same from JSON text; `source` names the file for messages and resolves relative paths.
Scene parseScene(const std::string& text, const std::filesystem::path& source,
                 const DriverRegistry& drivers = {});

/// @brief `text` (a scene's JSON) with settings replaced, for the CLI's `--set`. Each
/// override is `pointer=value`: a JSON pointer into the document, with or without its
/// leading '/' ("capture/duration_seconds=1", "/drivers/0/solver/particle_radius=0.02"),
/// and a JSON value ("1", "true", "[0, 0, 1]", "\"builtin:cup\"") or, when the text is not
/// JSON, that text as a string (`object/mesh=builtin:cup`). Missing object keys are added
/// (and then validated as the file's own: a misspelt key is an unknown key); array
/// elements must exist.
/// @throw ConfigError naming the override and what is wrong with it.
std::string applyOverrides(const std::string& text, const std::vector<std::string>& overrides,
                           const std::string& source);

/// @brief Folder of the built-in scene library: $IL_SCENE_LIBRARY when set, else
/// `../share/interaction_landscapes/scenes/library` beside the running program when it
/// exists (an installed tree), else the source tree's scenes/library.
std::filesystem::path sceneLibraryDir();
/// Folder of the built-in dataset specs: `datasets/` beside the scene library.
std::filesystem::path datasetLibraryDir();
/// Resolves a scene argument: an existing path, or a library scene name ("sweep_chair").
std::filesystem::path resolveScenePath(const std::string& nameOrPath);

}  // namespace il::scenes
