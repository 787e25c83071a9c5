#pragma once
/// @file
/// @brief What a solver's particles will cost before they are allocated, and the limit
/// they must stay under.
///
/// A scene whose particle count cannot fit used to grow for minutes towards the OOM killer.
/// The solver now checks every allocation of particles against a limit
/// (SolverSettings::memory_limit_gib; 0 = what the machine has available,
/// il::availableMemoryBytes) before making it: a fluid block and a boundary mesh by their
/// counts computed up front, emitted fluid as it grows. The model is bytes per particle,
/// calibrated against Solver::memoryUsage() (tests/sph_memory_test.cpp checks it on
/// several scenes).

#include <cstddef>
#include <cstdint>
#include <string>

#include "il/core/mesh.h"
#include "il/core/types.h"
#include "il/sph/solver_settings.h"

namespace il::sph {

/// @brief Particle counts, and the bytes the model gives them.
struct MemoryEstimate {
  double fluid_particles = 0;  ///< double: a count from a user's box can exceed size_t
  double boundary_particles = 0;
  double bytes = 0;
};

/// Bytes a fluid particle holds at rest: its arrays, the pressure solver's state, the
/// neighbour lists (expected neighbours from the support radius) and the grid.
double fluidBytesPerParticle(const SolverSettings& settings);
/// Bytes a boundary particle holds (positions, velocities, volumes, triangle, grid).
double boundaryBytesPerParticle();

/// Sites per axis of the fluid lattice (spacing 2r) in `box`, as addFluidBlockAvoidingBoundaries
/// lays it out; in double, so that a 1 km box at 1 mm does not overflow.
Vec3d latticeDimensions(const Aabb& box, double particleRadius);
/// Their product: the sites of the fluid lattice in `box`.
double latticeSiteCount(const Aabb& box, double particleRadius);
/// Boundary particles of a mesh sampled at the solver's 1.5 r: area / (1.5 r)^2.
double boundaryParticleEstimate(const TriangleMesh& mesh, double particleRadius);

/// A particle count for messages: "59319", "3.2e+07" (exact below 10^7).
std::string formatCount(double count);

MemoryEstimate estimateMemory(const SolverSettings& settings, double fluidParticles,
                              double boundaryParticles);

/// memory_limit_gib in bytes, or availableMemoryBytes() when it is 0 (0 when unknown).
std::uint64_t memoryLimitBytes(const SolverSettings& settings);

/// @brief Throws when `estimate` exceeds the limit. `what` says what is being added
/// ("fluid block of 3.2e7 sites", "boundary 'tank'"). ConfigError before a run (`running`
/// false), RuntimeFailure during one.
void requireMemory(const SolverSettings& settings, const MemoryEstimate& estimate,
                   const std::string& what, bool running);

}  // namespace il::sph
