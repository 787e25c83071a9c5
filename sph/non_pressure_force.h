#pragma once
/// @file
/// @brief Hook for non-pressure forces (viscosity, surface tension, user forces).

#include <limits>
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
  /// The largest stable time step this force allows (explicit viscosity limits it).
  virtual double maxTimeStepSeconds(const StepContext&) const {
    return std::numeric_limits<double>::infinity();
  }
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

/// @brief Physical viscosity as SPlisHSPlasH's "standard" model (Viscosity_Standard), the
/// SPH Laplacian of Monaghan 2005 ("Smoothed particle hydrodynamics", Rep. Prog. Phys. 68,
/// eq. 6.10 form):
///   a_i = d nu sum_j (m_j / rho_j) (v_ij . x_ij) / (|x_ij|^2 + 0.01 h^2) gradW_ij,
/// d = 2 (dim + 2) = 10, which reproduces nu Laplacian(v) for smooth flows (tested against
/// a quadratic field). With `boundaryNu` > 0 the Akinci boundary particles add the same
/// term with their volume and velocity (wall friction; moving walls drag the fluid).
class ViscosityStandard final : public NonPressureForce {
 public:
  /// @param nu, boundaryNu kinematic viscosities, m^2/s.
  ViscosityStandard(double nu, double boundaryNu) : nu_(nu), boundaryNu_(boundaryNu) {}
  std::string name() const override { return "standard"; }
  void addAccelerations(const StepContext& ctx, double timeStepSeconds,
                        std::span<Vec3f> accelerations) override;
  /// Forward Euler's stability limit for this operator, dt <= 0.6 r^2 / max(nu, boundaryNu).
  /// From the operator's Fourier symbol on a lattice of spacing 2r (cubic spline): shear
  /// modes grow beyond dt = 0.65 r^2/nu at a support of 3r, 0.70 at 4r, 1.15 at 5r, 1.75
  /// at 6r; compressive modes (0.56 r^2/nu at 4r) are removed by the pressure solve. (The
  /// textbook 0.125 l^2/nu with l = h/2 gives 0.5 r^2/nu at 4r: too strict, and wrong in
  /// its trend with h.) SPlisHSPlasH has no such limit and runs r = 8 mm, nu = 0.01 at
  /// 5 ms, beyond 0.70 r^2/nu = 4.5 ms.
  double maxTimeStepSeconds(const StepContext& ctx) const override;

 private:
  double nu_, boundaryNu_;
};

}  // namespace il::sph
