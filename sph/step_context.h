#pragma once
/// @file
/// @brief What the solver hands its pluggable parts (pressure solvers, forces) each step.

#include <cstdint>
#include <span>

#include "il/core/types.h"
#include "il/sph/kernels.h"
#include "il/sph/neighbor_grid.h"
#include "il/sph/solver_settings.h"

namespace il::sph {

/// @brief Neighbourhood of the fluid at the start of a step, with the kernel gradient
/// cached per pair k (the pair i -> j = lists.indices[k]): gradScale[k] = f with
/// gradW(x_i - x_j) = f (x_i - x_j) bit for bit. Fluid-fluid lists exclude i itself.
///
/// Why a scalar and not the gradient 3-vector: 4 instead of 12 bytes per pair (the pair
/// arrays are most of the solver's memory), and the pressure iterations rebuild gradW
/// from positions they hold padded to 4 floats anyway (PressureSolverDFSPH). On its own
/// the change measured neutral at one thread on the dam break (the pair data sit in the
/// 480 MB L3 there; the iterations are bound by instructions, not bandwidth).
///
/// W itself is not cached (until session 6 it was: another 4 bytes per pair, 15 % of the
/// solver's memory at 227 k particles, read by the density sum and XSPH only): a force
/// that needs it evaluates StepContext::kernel at |x_i - x_j|.
struct PairData {
  const NeighborLists* lists = nullptr;
  std::span<const float> gradScale;  ///< 1/m^5
  std::span<const Vec3f> points;     ///< positions the indices refer to (fluid or boundary)

  /// gradW(x_i - x_j) of pair k, 1/m^4; `xi` is the query particle's position.
  Vec3f gradW(std::size_t k, const Vec3f& xi) const {
    return gradScale[k] * (xi - points[lists->indices[k]]);
  }
};

/// @brief One wall plane within reach of a fluid particle under the distance boundary
/// model (SolverSettings::boundary_model "distance"): the wall's terms, each the integral
/// over the half-space beyond the plane (sph/wall_integrals.h) of what a sum over Akinci
/// boundary particles would take, weighted for the particle's other planes (a concave
/// corner has several; Solver::findWalls) so that sums over a particle's contacts give its
/// total. Computed at the step's start.
struct WallContact {
  Vec3f normal = Vec3f::Zero();    ///< unit, from the wall towards the particle
  Vec3f velocity = Vec3f::Zero();  ///< the wall's velocity at its closest point, m/s
  Vec3f gradient = Vec3f::Zero();  ///< integral of gradW (1/m): the Sigma_b V_b gradW_ib
  float distance = 0;              ///< signed distance s to the solid's plane (m), > 0 outside it
  float density = 0;               ///< integral of W: the Sigma_b V_b W_ib (density ratio)
  float neighbors = 0;             ///< lattice sites of the solid inside the support
  /// Viscosity integrals (1/m^3), WallIntegrals::frictionNormal and frictionTangential;
  /// 0 unless the solver's boundary_viscosity is positive (no force reads them then).
  float frictionNormal = 0;
  float frictionTangential = 0;
  std::uint32_t object = 0;    ///< boundary index
  std::uint32_t triangle = 0;  ///< the mesh triangle holding the closest point
};

/// @brief Convergence report of the last step (pressure solvers fill their part).
struct StepStats {
  std::uint64_t step = 0;             ///< number of the step (0-based)
  double timeStepSeconds = 0;         ///< dt taken
  int pressureIterations = 0;         ///< constant-density (DFSPH) iterations
  double densityErrorPercent = 0;     ///< mean predicted density error reached, % of rho0
  int divergenceIterations = 0;       ///< divergence-free solve iterations
  double divergenceErrorPercent = 0;  ///< mean divergence error reached, % of rho0 per step
  double maxSpeedMetresPerSecond = 0;
  std::size_t correctedParticles = 0;  ///< particles moved by the boundary correction
  std::size_t cappedParticles = 0;     ///< particles whose pressure velocity change was capped
};

/// @brief Spans over the solver's state for one step. Valid only during the call.
///
/// Densities are ratios rho/rho0 (dimensionless); `volumes` are V_i = m_i / rho0.
struct StepContext {
  const SolverSettings* settings = nullptr;
  const Kernel* kernel = nullptr;  ///< the solver's smoothing kernel
  float restDensity = 1000.f;
  std::span<const Vec3f> positions;
  std::span<Vec3f> velocities;
  std::span<const float> volumes;
  std::span<const float> densityRatios;
  std::span<float> pressures;  ///< out: Pa, for output and users
  PairData fluid;              ///< fluid-fluid pairs
  PairData boundary;           ///< fluid-boundary pairs (indices into boundary arrays)
  std::span<const float> boundaryVolumes;
  std::span<const Vec3f> boundaryVelocities;
  /// Distance-model walls: those of particle i are walls[wallOffsets[i], wallOffsets[i+1]).
  /// Every boundary term of a solver or force is the sum over `boundary` pairs (particle
  /// boundaries) plus the sum over these (a scene may use either model).
  std::span<const std::uint32_t> wallOffsets;
  std::span<const WallContact> walls;
  StepStats* stats = nullptr;

  std::size_t size() const { return positions.size(); }
  std::span<const WallContact> wallsOf(std::size_t i) const {
    if (wallOffsets.empty()) return {};  // a context without walls (hand-made in tests)
    return walls.subspan(wallOffsets[i], wallOffsets[i + 1] - wallOffsets[i]);
  }
};

}  // namespace il::sph
