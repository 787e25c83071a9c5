// Energy: a water column collapsing in a closed tank may only lose energy. Kinetic plus
// potential energy E = sum m (|v|^2 / 2 + g z) starts at the column's potential energy;
// viscosity, the pressure solve's dissipation and inelastic wall contact take energy out,
// and nothing in a closed tank puts any in. A spurious jet (a particle squeezed out of a
// corner by the pressure solve climbing far above the column, issue 13) shows up as energy
// growth, whatever its height.
//
// The tank and block are SPlisHSPlasH's DamBreakModel in this project's frame (z up): a
// 4 x 1.5 x 3 m tank, a 1 m cube of water 0.05 m from the back wall and the floor and
// centred in depth, at the peer file's own radius (r = 0.025 m: 19^3 = 6,859 particles).
//
// Measured (DFSPH, 1.5 s, 478 steps): no step gains energy; 72.2 % of E0 is left at the end.
// The front still runs up the far wall to the 3 m ceiling at 0.70 s (122 of 6,859 particles
// above 2 m), so that run-up is not energy the solver makes. The likely cause is the wall
// jet along frictionless walls: the Akinci boundary here has no boundary viscosity, whereas
// SPlisHSPlasH's standard viscosity has a boundary term (its run-up peaks at 1.87 m, issue
// 13); not verified against the peer in this test. WCSPH gives the same picture (73.9 %,
// 2.99 m, measured on a block 0.05 m lower) in 3x the steps and is left out to keep the
// suite short.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>

#include "il/sph/boundary.h"
#include "il/sph/solver.h"

namespace il::sph {
namespace {

struct EnergyTrace {
  double initial = 0, maxGain = 0, final = 0, maxHeight = 0, maxGainTime = 0, maxHeightTime = 0;
  std::size_t mostAbove15 = 0, mostAbove2 = 0;
  std::size_t particles = 0, steps = 0;
};

double energy(const Solver& s) {
  const double g = -s.settings().gravity.z();
  double e = 0;
  for (std::size_t i = 0; i < s.particleCount(); ++i) {
    const Vec3f& v = s.velocities()[i];
    e += 0.5 * double(v.squaredNorm()) + g * double(s.positions()[i].z());
  }
  return e * double(s.particleMassKg());
}

EnergyTrace collapse(const std::string& pressureSolver, double seconds) {
  SolverSettings s;
  s.particle_radius = 0.025;
  s.pressure_solver = pressureSolver;
  Solver solver(s);
  solver.addBoundary(makeBoxMesh(Aabb(Vec3f(0, 0, 0), Vec3f(4.f, 1.5f, 3.f))), "tank");
  EnergyTrace t;
  const float r = float(s.particle_radius);  // the cube less r a side: the peer's 19^3
  t.particles = solver.addFluidBlock(
      Aabb(Vec3f(0.05f + r, 0.25f + r, 0.05f + r), Vec3f(1.05f - r, 1.25f - r, 1.05f - r)),
      Vec3f::Zero());
  t.initial = energy(solver);
  solver.addStepCallback([&](const Solver& sv) {
    const double gain = energy(sv) - t.initial;
    if (gain > t.maxGain) {
      t.maxGain = gain;
      t.maxGainTime = sv.timeSeconds();
    }
    std::size_t above15 = 0, above2 = 0;
    for (const Vec3f& x : sv.positions()) {
      if (x.z() > t.maxHeight) {
        t.maxHeight = x.z();
        t.maxHeightTime = sv.timeSeconds();
      }
      above15 += x.z() > 1.5f;
      above2 += x.z() > 2.f;
    }
    t.mostAbove15 = std::max(t.mostAbove15, above15);
    t.mostAbove2 = std::max(t.mostAbove2, above2);
    ++t.steps;
  });
  solver.advance(seconds);
  t.final = energy(solver);
  return t;
}

TEST(SphEnergy, CollapsingColumnNeverGainsEnergy) {
  for (const char* solver : {"dfsph"}) {  // add "wcsph" to check the other solver (14 s)
    const EnergyTrace t = collapse(solver, 1.5);
    std::printf(
        "%s: %zu particles, %zu steps; E0 = %.1f J, largest gain %.3g J (%.3f %% of E0) "
        "at %.3f s, final %.1f J (%.1f %%), highest particle %.2f m at %.3f s; at most "
        "%zu particles above 1.5 m, %zu above 2 m\n",
        solver, t.particles, t.steps, t.initial, t.maxGain, 100 * t.maxGain / t.initial,
        t.maxGainTime, t.final, 100 * t.final / t.initial, t.maxHeight, t.maxHeightTime,
        t.mostAbove15, t.mostAbove2);
    ASSERT_EQ(t.particles, 6859u);
    // The pressure solves leave density errors of 0.05 % (DFSPH) to ~1 % (WCSPH) of rest:
    // the fluid's compression energy is far below 0.5 % of E0.
    EXPECT_LT(t.maxGain, 0.005 * t.initial) << solver;
    EXPECT_LT(t.final, t.initial) << solver;
  }
}

}  // namespace
}  // namespace il::sph
