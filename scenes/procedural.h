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

/// A cup: an open cylinder with a bottom, walls `thickness` thick, as a closed solid
/// (outer wall, inner wall, rim, outer and inner bottom; outward winding). Standing on z = 0.
/// The builtin "cup" is 0.3 m across and 0.25 m tall with 0.02 m walls: a bucket-sized cup,
/// so that SPH particles of r = 0.01 m resolve it (the wall is 2r thick).
TriangleMesh makeCup(float outerRadius = 0.15f, float height = 0.25f, float thickness = 0.02f,
                     int segments = 48);
/// A simple car of boxes and wheels, about 1.0 x 0.5 x 0.4 m (a 1:4 model), nose towards -x:
/// body, cabin and four cylindrical wheels, overlapping (a triangle soup).
TriangleMesh makeCar();

/// The builtin "paddle" (a stirrer) is a box 0.02 x 0.08 x 0.25 m standing on z = 0.

/// Names accepted after "builtin:".
std::vector<std::string> builtinMeshNames();
/// @throw ConfigError for an unknown name (lists the valid ones).
TriangleMesh builtinMesh(const std::string& name);

}  // namespace il::scenes
