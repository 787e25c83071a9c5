#pragma once
/// @file
/// @brief VTK frames of the solver's particles for ParaView.

#include <filesystem>

#include "il/sph/solver.h"

namespace il::sph {

/// @brief Writes the fluid particles as legacy VTK POLYDATA with point fields "velocity"
/// (m/s), "density" (kg/m^3), "pressure" (Pa) and "id". VTK fields here are float, so "id"
/// is exact below 2^24; when larger ids exist, "id_high" holds id >> 24 and "id" id & 0xffffff.
/// @throw IoError naming the file.
void writeParticlesVtk(const std::filesystem::path& path, const Solver& solver);

/// @brief Writes the boundary particles (world positions) with their "volume" (m^3), or,
/// under the mesh boundary model ("distance"), the boundary meshes posed in the world as
/// one triangle mesh with the point field "boundary" (the boundary's index).
void writeBoundaryVtk(const std::filesystem::path& path, const Solver& solver);

}  // namespace il::sph
