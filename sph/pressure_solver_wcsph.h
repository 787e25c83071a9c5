#pragma once
/// @file
/// @brief Weakly compressible SPH pressure (Becker & Teschner 2007).

#include "il/sph/pressure_solver.h"

namespace il::sph {

/// @brief WCSPH of Becker & Teschner, "Weakly compressible SPH for free surface flows",
/// SCA 2007: Tait equation p = B ((rho/rho0)^gamma - 1), symmetric pressure force, and
/// boundary pressure mirrored onto boundary particles (Akinci et al. 2012, eq. 10).
///
/// Negative pressures are clamped to 0: the free surface is density-deficient under
/// summation density, and tension there would clump particles (tensile instability).
/// The time step is additionally bounded by the speed of sound c = sqrt(B gamma / rho0):
/// dt <= cfl * 0.4 * 2r / c.
class PressureSolverWCSPH final : public PressureSolver {
 public:
  explicit PressureSolverWCSPH(const SolverSettings& settings);
  std::string name() const override { return "wcsph"; }
  void beginStep(StepContext& ctx, double previousTimeStepSeconds) override {}
  double maxTimeStepSeconds(const StepContext& ctx) const override;
  void solve(StepContext& ctx, double timeStepSeconds) override;
  void remap(std::span<const std::uint32_t> oldIndexOfNew) override {}
  std::size_t memoryBytes() const override { return scaled_.capacity() * sizeof(float); }

 private:
  double stiffnessPascal_, exponent_, soundSpeed_, particleDiameter_, cfl_;
  std::vector<float> scaled_;  // p / (rho0 (rho/rho0)^2), m^2/s^2
};

}  // namespace il::sph
