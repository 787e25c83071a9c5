#pragma once
// SPlisHSPlasH's DamBreakModel (data/Scenes/DamBreakModel.json, y up there) in this
// project's frame, z up, as scenes/library/dam_break.json: shared by sph_bench and
// sph_time_to_solution.

#include "il/sph/boundary.h"
#include "il/sph/solver.h"

namespace il::bench {

/// The peer's solver settings for the scene at radius r: DFSPH, cubic spline with support
/// 4r, 0.05 % density and 0.1 % divergence error, CFL 1, at most 5 ms, its standard
/// viscosity (method 1) with nu = 0.01 m^2/s.
inline sph::SolverSettings peerDamBreakSettings(double radius) {
  sph::SolverSettings s;
  s.particle_radius = radius;
  s.kernel = "cubic_spline";
  s.support_factor = 4;
  s.pressure_solver = "dfsph";
  s.density_error_percent = 0.05;
  s.divergence_error_percent = 0.1;
  s.cfl_factor = 1;
  s.max_time_step_seconds = 0.005;
  s.viscosity_model = "standard";
  s.viscosity = 0.01;
  return s;
}

/// A 4 m long, 1.5 m deep, 3 m tall tank and the 1 m water cube 0.05 m from the back wall
/// (x) and the floor, centred in depth. The block is the cube shrunk by r on every side, so
/// that the lattice holds the peer's particle count (39^3 = 59,319 at r = 0.0125 m).
inline void addPeerDamBreak(sph::Solver& solver) {
  const float r = float(solver.settings().particle_radius);
  solver.addBoundary(sph::makeBoxMesh(Aabb(Vec3f(0, 0, 0), Vec3f(4, 1.5f, 3))), "tank");
  solver.addFluidBlock(
      Aabb(Vec3f(0.05f + r, 0.25f + r, 0.05f + r), Vec3f(1.05f - r, 1.25f - r, 1.05f - r)),
      Vec3f::Zero());
}

}  // namespace il::bench
