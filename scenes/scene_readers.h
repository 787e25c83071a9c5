#pragma once
/// @file
/// @brief Internal: the scene-file readers that scene.cpp and scene_skinned.cpp share.
/// Not part of the public API; messages follow json_reader.h (file and JSON path).

#include <filesystem>
#include <string>

#include "il/scenes/json_reader.h"
#include "il/scenes/scene.h"

namespace il::scenes::detail {

/// @brief Metres per unit of `units` (m, cm, mm, in, ft).
/// @throw ConfigError "<where> is '<units>' (valid: ...)" for any other name.
double unitScale(const std::string& units, const std::string& where);

/// @brief Reads a `transform` object (translate, rotate_deg, scale) into `t`.
/// @throw ConfigError on an unknown key, a non-finite value or scale <= 0.
void readTransform(ObjectReader r, TransformSpec& t);

/// @brief Reads a rigid or skinned driver's optional `particle_seed` into `d.particle_seed`.
void readParticleSeed(ObjectReader& r, DriverSpec& d);

/// @brief Reads the keys of a driver of type "skinned" (rig + action, or file + clip) into
/// `d.skinned`, `d.file` and `d.particle_count`; the caller reads `type` and calls finish().
/// @param sceneDir directory that relative file names are resolved against
/// @param file the scene file, named in messages
/// @throw ConfigError naming the file and JSON path of the first bad key
void readSkinnedDriver(ObjectReader& r, DriverSpec& d, const std::filesystem::path& sceneDir,
                       const std::string& file);

}  // namespace il::scenes::detail
