#pragma once
/// @file
/// @brief Hook for non-pressure forces (viscosity, surface tension, user forces).

#include <span>
#include <string>

#include "il/sph/step_context.h"

namespace il::sph {

/// @brief A force that adds accelerations before the pressure solve.
///
/// Called once per step after gravity was written into `accelerations` (m/s^2). An
/// implementation gathers into its own particle i (never scatters into neighbours) and
/// may use the cached neighbour pairs in `ctx`. Surface tension (e.g. Akinci et al. 2013)
/// plugs in here; none is built in.
class NonPressureForce {
 public:
  virtual ~NonPressureForce() = default;
  virtual std::string name() const = 0;
  /// @param timeStepSeconds the previous step's dt (the new one depends on the result).
  virtual void addAccelerations(const StepContext& ctx, double timeStepSeconds,
                                std::span<Vec3f> accelerations) = 0;
};

/// @brief XSPH viscosity as in SPlisHSPlasH (Schechter & Bridson, "Ghost SPH for animating
/// water", ACM TOG 31(4), 2012, eq. 4): a_i = (c/dt) sum_j (m_j/rho_j) (v_j - v_i) W_ij,
/// i.e. each step moves v_i a fraction c towards the smoothed neighbour velocity.
/// Fluid-fluid only: boundaries stay free-slip (no wall friction).
class ViscosityXSPH final : public NonPressureForce {
 public:
  /// @param coefficient c in [0, 1), dimensionless.
  explicit ViscosityXSPH(double coefficient) : c_(coefficient) {}
  std::string name() const override { return "xsph"; }
  void addAccelerations(const StepContext& ctx, double timeStepSeconds,
                        std::span<Vec3f> accelerations) override;

 private:
  double c_;
};

}  // namespace il::sph
