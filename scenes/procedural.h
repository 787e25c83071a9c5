#pragma once
/// @file
/// @brief Procedural objects, so that built-in scenes run without downloads.
///
/// Scene files name them as `"mesh": "builtin:<name>"`. Sizes are in metres; objects stand
/// on z = 0 (z is up) and are centred in x and y.

#include <string>
#include <vector>

#include "core/mesh.h"

namespace il::scenes {

/// Axis-aligned box with the given edge lengths, centred at `centre`.
TriangleMesh makeBox(const Vec3f& size, const Vec3f& centre = Vec3f::Zero());
/// UV sphere (closed, consistent winding).
TriangleMesh makeSphere(float radius, int segments = 32, int rings = 16);
/// Closed cylinder along z from 0 to height.
TriangleMesh makeCylinder(float radius, float height, int segments = 32);
/// A chair of six overlapping boxes (seat, back, four legs): a triangle soup, as real
/// furniture models often are. About 0.5 x 0.5 x 0.9 m.
TriangleMesh makeChair();

/// Names accepted after "builtin:".
std::vector<std::string> builtinMeshNames();
/// @throw ConfigError for an unknown name (lists the valid ones).
TriangleMesh builtinMesh(const std::string& name);

}  // namespace il::scenes
