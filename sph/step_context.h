#pragma once
/// @file
/// @brief What the solver hands its pluggable parts (pressure solvers, forces) each step.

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
  StepStats* stats = nullptr;

  std::size_t size() const { return positions.size(); }
};

}  // namespace il::sph
