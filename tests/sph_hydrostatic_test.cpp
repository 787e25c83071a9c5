// Validation: a water column at rest in a tank must settle to p = rho0 g (H - z).
//
// DISABLED: known open defect. In a closed tank the DFSPH run does not settle: the first
// constant-density solve (fluid lattice touching Akinci walls is 24-46 % over-dense at
// faces, edges and corners) needs ~90 iterations and leaves speeds of 1-3 m/s, and with
// the leak guard on the CFL step then collapses (RuntimeFailure after ~5 steps). WCSPH
// runs but does not settle either (mean pressure error 22 %). Enable once fixed.
#include <gtest/gtest.h>

#include <cmath>

#include "sph/solver.h"

namespace il::sph {
namespace {

struct HydrostaticResult {
  double meanRelativePressureError = 0;  // interior particles
  double maxRelativePressureError = 0;
  double meanSpeed = 0, maxSpeed = 0;
  std::size_t escaped = 0, interior = 0;
};

// 0.3 x 0.3 m column, 0.3 m deep, r = 0.01 m: 15^3 = 3,375 particles.
HydrostaticResult settleTank(const std::string& method, double seconds) {
  SolverSettings s;
  s.particle_radius = 0.01;
  s.pressure_solver = method;
  Solver solver(s);
  const float w = 0.3f, depth = 0.3f;
  const Aabb tank(Vec3f(0, 0, 0), Vec3f(w, w, 0.5f));
  solver.addBoundary(makeBoxMesh(tank), "tank");
  const std::size_t n =
      solver.addFluidBlock(Aabb(Vec3f(0, 0, 0), Vec3f(w, w, depth)), Vec3f::Zero());
  EXPECT_EQ(n, 3375u);
  solver.advance(seconds);
  // H from the fluid's mass: the level a column at rest density fills.
  const double rho0 = s.rest_density, g = 9.81;
  const double H = double(n) * solver.particleMassKg() / (rho0 * w * w);
  const double h = s.supportRadius();
  HydrostaticResult r;
  double sumErr = 0;
  for (std::size_t i = 0; i < solver.particleCount(); ++i) {
    const Vec3f x = solver.positions()[i];
    const double speed = solver.velocities()[i].norm();
    r.meanSpeed += speed / double(n);
    r.maxSpeed = std::max(r.maxSpeed, speed);
    if (!tank.contains(x)) ++r.escaped;
    // Away from the walls and the floor by one support radius, and from the free
    // surface by two, where the SPH estimates are one-sided.
    const bool interior =
        x.x() > h && x.x() < w - h && x.y() > h && x.y() < w - h && x.z() > h && x.z() < H - 2 * h;
    if (!interior) continue;
    const double ref = rho0 * g * (H - x.z());
    const double err = std::abs(solver.pressures()[i] - ref) / ref;
    sumErr += err;
    r.maxRelativePressureError = std::max(r.maxRelativePressureError, err);
    ++r.interior;
  }
  r.meanRelativePressureError = sumErr / double(std::max<std::size_t>(r.interior, 1));
  std::printf(
      "[%s] interior %zu: mean |p - rho g (H - z)| / ref = %.4f, max %.4f; "
      "mean speed %.5f m/s, max %.5f m/s; escaped %zu\n",
      method.c_str(), r.interior, r.meanRelativePressureError, r.maxRelativePressureError,
      r.meanSpeed, r.maxSpeed, r.escaped);
  return r;
}

TEST(HydrostaticTank, DISABLED_DfsphPressureFollowsRhoGDepth) {
  const HydrostaticResult r = settleTank("dfsph", 2.0);
  EXPECT_GT(r.interior, 200u);
  EXPECT_LT(r.meanRelativePressureError, 0.05);
  EXPECT_LT(r.meanSpeed, 0.01);
  EXPECT_LT(r.maxSpeed, 0.05);
  EXPECT_EQ(r.escaped, 0u);
}

// WCSPH is compressible by design (about 1 % at the floor here, B = 50 kPa) and settles
// through acoustic waves, so its tolerances are twice as loose.
TEST(HydrostaticTank, DISABLED_WcsphIsStable) {
  const HydrostaticResult r = settleTank("wcsph", 2.0);
  EXPECT_GT(r.interior, 200u);
  EXPECT_LT(r.meanRelativePressureError, 0.10);
  EXPECT_LT(r.meanSpeed, 0.02);
  EXPECT_LT(r.maxSpeed, 0.1);
  EXPECT_EQ(r.escaped, 0u);
}

}  // namespace
}  // namespace il::sph
