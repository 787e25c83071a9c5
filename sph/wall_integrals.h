#pragma once
/// @file
/// @brief Kernel integrals over a solid half-space: what a wall contributes to a fluid
/// particle's sums under the distance boundary model (SolverSettings::boundary_model).
///
/// A wall seen from a particle is approximated by the half-space beyond the tangent plane
/// at its closest point, filled with material at the rest density (the idea of the wall
/// weight functions of Harada et al. 2007, "Smoothed particle hydrodynamics on GPUs"; the
/// density maps of Koschier & Bender 2017 integrate the exact solid instead, and the
/// volume maps of Bender et al. 2019 concentrate it at the closest point). Every sum the
/// solver takes over Akinci boundary particles, Sigma_b V_b f(x_i - x_b), becomes the
/// integral of f over that half-space, a function of one number: the particle's signed
/// distance s to the plane (s > 0 outside the solid). Exact for flat walls. The solver
/// (Solver::findWalls) takes one plane per wall of a concave edge or corner and combines
/// their half-spaces as 1 - prod (1 - D_k); a convex edge or a body thinner than the
/// support is one half-space, which over-counts its solid. The solid's plane is the mesh's
/// and the solver scales every integral but the neighbour count by the solid's packing
/// (packingForRestDistance), which sets where the fluid rests.
///
/// Why tables and not the closed forms: they hold for any kernel of the solver (cubic
/// spline, Wendland) from its W alone, integrated once in double precision.

#include <vector>

#include "il/sph/kernels.h"

namespace il::sph {

class WallIntegrals {
 public:
  /// @param latticeSpacingMetres the fluid's lattice spacing 2r, for neighbourCount.
  WallIntegrals(const Kernel& kernel, float latticeSpacingMetres);

  float supportRadius() const { return h_; }

  /// Integral of W over the half-space: the wall's share of the density ratio rho / rho0.
  /// 1/2 at s = 0, 0 for s >= h, 1 - density(-s) for s < 0.
  float density(float s) const { return lookup(density_, s); }
  /// Magnitude of the integral of gradW (1/m): the gradient of density() with respect to
  /// the particle's position is -densitySlope(s) n, n the unit normal from the wall to the
  /// particle.
  float densitySlope(float s) const { return lookup(slope_, s); }
  /// Lattice sites of spacing 2r of the half-space inside the support: the wall's share of
  /// the neighbour count (the solvers' free-surface tests).
  float neighbourCount(float s) const { return lookup(count_, s); }
  /// The integral over the half-space of gradScale(|u|) u u^T / (|u|^2 + 0.01 h^2), u from
  /// the solid point to the particle (1/m^3): the wall term of Monaghan's viscosity, split
  /// into its normal (n n^T) and tangential (I - n n^T) parts.
  float frictionNormal(float s) const { return lookup(frictionNormal_, s); }
  float frictionTangential(float s) const { return lookup(frictionTangential_, s); }

  /// How much denser than the fluid's lattice a solid half-space beginning at the wall
  /// must be for a fluid lattice's first layer to rest at `restDistance` from it: the
  /// lattice layers a particle r from the solid misses, density(r), over what the solid
  /// gives at the rest distance, density(restDistance). 1 when they are equal.
  /// @pre restDistance < supportRadius() (SolverSettings::validate checks it).
  float packingForRestDistance(float radius, float restDistance) const {
    return density(radius) / density(restDistance);
  }

 private:
  float lookup(const std::vector<float>& table, float s) const;

  float h_;
  float scale_;  // table intervals per metre
  std::vector<float> density_, slope_, count_, frictionNormal_, frictionTangential_;
};

}  // namespace il::sph
