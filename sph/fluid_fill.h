#pragma once
/// @file
/// @brief Initial fluid that avoids the solver's boundary objects.

#include <cstddef>
#include <cstdint>
#include <span>

#include "il/core/mesh.h"
#include "il/core/types.h"

namespace il::sph {

class Solver;

/// @brief Generalised winding number of `mesh` at `p` (Jacobson et al. 2013, "Robust
/// inside-outside segmentation using generalized winding numbers"): about 1 inside a closed
/// surface, 0 outside, whatever the connectivity, so triangle soups of overlapping closed
/// parts work. The sign follows the winding (-1 inside an inward-wound surface).
double windingNumber(const TriangleMesh& mesh, const Vec3f& p);

/// @brief Fills `box` on the lattice of Solver::addFluidBlock (spacing 2r, first site r
/// inside the min corner), leaving out the sites closer than
/// max(`clearanceMetres`, boundary_rest_distance_factor r) to any boundary object of
/// `solver` (at its current pose) and the sites inside a solid one (|winding number| >
/// 0.5). Without this, a fluid block that overlaps a wall, a stirrer or the observed object
/// traps particles inside the solid.
///
/// The wall clearance (2.25 r by default) is the rest distance of a single Akinci layer:
/// a lattice site r from a wall starts 55 % over-dense, and the first pressure solve turns
/// that into metres per second. On a lattice aligned with a wall this drops the first
/// layer (r from the wall) and keeps the second (3 r), which then settles towards ~2.2 r.
/// @param solid solid[b] != 0 when boundary b is a solid whose inside is no fluid's place;
///        0 for hollow ones (a closed tank the fluid sits in, open tunnel walls). Boundaries
///        past the end of the span count as solid.
/// @return particles added.
std::size_t addFluidBlockAvoidingBoundaries(Solver& solver, const Aabb& box,
                                            const Vec3f& velocityMetresPerSecond,
                                            float clearanceMetres,
                                            std::span<const std::uint8_t> solid = {});

}  // namespace il::sph
