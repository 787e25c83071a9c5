#include "il/sph/pressure_solver_wcsph.h"

#include <cmath>
#include <limits>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

namespace il::sph {

using Range = tbb::blocked_range<std::size_t>;

PressureSolverWCSPH::PressureSolverWCSPH(const SolverSettings& s)
    : stiffnessPascal_(s.wcsph_stiffness),
      exponent_(s.wcsph_exponent),
      soundSpeed_(std::sqrt(s.wcsph_stiffness * s.wcsph_exponent / s.rest_density)),
      particleDiameter_(2 * s.particle_radius),
      cfl_(s.cfl_factor) {}

double PressureSolverWCSPH::maxTimeStepSeconds(const StepContext&) const {
  return cfl_ * 0.4 * particleDiameter_ / soundSpeed_;
}

void PressureSolverWCSPH::solve(StepContext& ctx, double dt) {
  const std::size_t n = ctx.size();
  scaled_.resize(n);
  const float rho0 = ctx.restDensity;
  tbb::parallel_for(Range(0, n), [&](const Range& r) {
    for (std::size_t i = r.begin(); i != r.end(); ++i) {
      const double ratio = ctx.densityRatios[i];
      const double p = std::max(0.0, stiffnessPascal_ * (std::pow(ratio, exponent_) - 1.0));
      ctx.pressures[i] = float(p);
      scaled_[i] = float(p / (rho0 * ratio * ratio));
    }
  });
  const float fdt = float(dt);
  tbb::parallel_for(Range(0, n), [&](const Range& r) {
    for (std::size_t i = r.begin(); i != r.end(); ++i) {
      const float si = scaled_[i];
      const Vec3f xi = ctx.positions[i];
      Vec3f a = Vec3f::Zero();
      const NeighborLists& fl = *ctx.fluid.lists;
      for (std::uint32_t k = fl.offsets[i]; k < fl.offsets[i + 1]; ++k) {
        const std::uint32_t j = fl.indices[k];
        a -= (ctx.volumes[j] * (si + scaled_[j])) * ctx.fluid.gradW(k, xi);
      }
      const NeighborLists& bl = *ctx.boundary.lists;
      for (std::uint32_t k = bl.offsets[i]; k < bl.offsets[i + 1]; ++k)
        a -= (ctx.boundaryVolumes[bl.indices[k]] * si) * ctx.boundary.gradW(k, xi);
      for (const WallContact& w : ctx.wallsOf(i)) a -= si * w.gradient;
      ctx.velocities[i] += fdt * a;
    }
  });
}

}  // namespace il::sph
