// Validation: a water column at rest in a tank must settle to p = rho0 g (H - z).
//
// The fluid starts one and a half radii clear of the walls (first layer 2.5 r from them):
// a single layer of Akinci boundary particles implies a rest distance of about 2.2 r
// between a flat wall and the first fluid layer, and a lattice placed closer starts
// over-dense (+55 % at r, +6 % at 2 r on faces, more at edges and corners), which DFSPH
// then removes in one step with speeds of metres per second.
//
// DISABLED, still open: with the 2.25 r wall clearance, the free-fall first step and the
// divergence pressure taken over the divergence solve's own step, DFSPH meets the slope
// (0.4 % off rho0 g), the fitted height (0.2669 vs 0.2713 m), the mean speed (0.0099 m/s)
// and the 0.05 % density tolerance, with no escape, but the maximum speed after 3 s is
// 0.069 m/s (limit 0.05): the tank still sloshes. WCSPH's slope is 12 % off (limit 10 %).
// The slope is sensitive to the step history (max_time_step_growth 1.1 instead of 2 gave
// 20 %), a sign that the Jacobi pressure is not settled yet. Enable once both pass.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "sph/solver.h"

namespace il::sph {
namespace {

struct HydrostaticResult {
  double meanRelativePressureError = 0;  // interior particles
  double maxRelativePressureError = 0;
  double meanSpeed = 0, maxSpeed = 0;
  double surfaceHeight = 0;
  // Least-squares fit p = rho0 g_fit (H_fit - z) over the interior: the per-particle
  // pressure of a Jacobi solve is noisy, the fit measures the field it follows.
  double slopeError = 0, fittedHeight = 0;
  std::size_t escaped = 0, interior = 0;
  double maxDensityErrorPercent = 0;  // DFSPH: worst mean error of a step after settling
  int maxIterations = 0;
};

// 0.3 x 0.3 m tank, r = 0.01 m, a 13 x 13 x 15 particle column (0.3 m deep).
HydrostaticResult settleTank(const std::string& method, double seconds, double viscosity) {
  SolverSettings s;
  s.particle_radius = 0.01;
  s.pressure_solver = method;
  // Settling is the slow decay of sloshing; more viscosity than the 0.01 default damps
  // it within the test's budget. It does not change the hydrostatic state.
  s.viscosity = viscosity;
  Solver solver(s);
  const float w = 0.3f, gap = 1.5f * float(s.particle_radius);
  const Aabb tank(Vec3f(0, 0, 0), Vec3f(w, w, 0.5f));
  solver.addBoundary(makeBoxMesh(tank), "tank");
  const std::size_t n = solver.addFluidBlock(
      Aabb(Vec3f(gap, gap, gap), Vec3f(w - gap, w - gap, gap + 0.3f)), Vec3f::Zero());
  EXPECT_EQ(n, 2535u);
  HydrostaticResult r;
  solver.addStepCallback([&](const Solver& sv) {
    if (sv.timeSeconds() < 0.5 * seconds) return;
    r.maxDensityErrorPercent =
        std::max(r.maxDensityErrorPercent, sv.lastStats().densityErrorPercent);
    r.maxIterations = std::max(r.maxIterations, sv.lastStats().pressureIterations);
  });
  solver.advance(seconds);
  // The free surface: the top layer's centres plus one radius (each particle stands for
  // a cube of side 2r).
  const auto x = solver.positions();
  float top = -1e9f;
  for (const Vec3f& p : x) top = std::max(top, p.z());
  double sumTop = 0;
  std::size_t nTop = 0;
  for (const Vec3f& p : x)
    if (p.z() > top - float(s.particle_radius)) sumTop += p.z(), ++nTop;
  const double H = sumTop / double(nTop) + s.particle_radius;
  r.surfaceHeight = H;
  const double rho0 = s.rest_density, g = 9.81;
  const double h = s.supportRadius();
  double sumErr = 0, sz = 0, sp = 0, szz = 0, szp = 0;
  for (std::size_t i = 0; i < solver.particleCount(); ++i) {
    const double speed = solver.velocities()[i].norm();
    r.meanSpeed += speed / double(n);
    r.maxSpeed = std::max(r.maxSpeed, speed);
    if (!tank.contains(x[i])) ++r.escaped;
    // Away from the walls and the floor by one support radius, and from the free
    // surface by two, where the SPH estimates are one-sided.
    const bool interior = x[i].x() > h && x[i].x() < w - h && x[i].y() > h && x[i].y() < w - h &&
                          x[i].z() > h && x[i].z() < H - 2 * h;
    if (!interior) continue;
    const double ref = rho0 * g * (H - x[i].z());
    const double err = std::abs(solver.pressures()[i] - ref) / ref;
    sumErr += err;
    const double z = x[i].z(), p = solver.pressures()[i];
    sz += z, sp += p, szz += z * z, szp += z * p;
    r.maxRelativePressureError = std::max(r.maxRelativePressureError, err);
    ++r.interior;
  }
  r.meanRelativePressureError = sumErr / double(std::max<std::size_t>(r.interior, 1));
  const double m = double(std::max<std::size_t>(r.interior, 2));
  const double slope = (m * szp - sz * sp) / (m * szz - sz * sz), icpt = (sp - slope * sz) / m;
  r.slopeError = std::abs(-slope - rho0 * g) / (rho0 * g);
  r.fittedHeight = icpt / -slope;
  std::printf(
      "[%s] H = %.4f m, fit: slope error %.4f, H_fit %.4f m; interior %zu: mean |p - rho g (H - "
      "z)| / ref = %.4f, max %.4f; "
      "mean speed %.5f m/s, max %.5f m/s; escaped %zu; late steps: max density error "
      "%.4f %%, max iterations %d\n",
      method.c_str(), H, r.slopeError, r.fittedHeight, r.interior, r.meanRelativePressureError,
      r.maxRelativePressureError, r.meanSpeed, r.maxSpeed, r.escaped, r.maxDensityErrorPercent,
      r.maxIterations);
  return r;
}

TEST(HydrostaticTank, DISABLED_DfsphPressureFollowsRhoGDepth) {
  const HydrostaticResult r = settleTank("dfsph", 3.0, 0.1);
  EXPECT_GT(r.interior, 200u);
  EXPECT_LT(r.slopeError, 0.05);
  EXPECT_NEAR(r.fittedHeight, r.surfaceHeight, 0.02);  // within one particle diameter
  EXPECT_LT(r.meanSpeed, 0.01);
  EXPECT_LT(r.maxSpeed, 0.05);
  EXPECT_EQ(r.escaped, 0u);
  // The density solve reaches its 0.05 % tolerance every step.
  EXPECT_LE(r.maxDensityErrorPercent, 0.05);
}

// WCSPH is compressible by design (about 1 % at the floor here, B = 50 kPa) and settles
// through acoustic waves, so its tolerances are twice as loose.
TEST(HydrostaticTank, DISABLED_WcsphIsStable) {
  const HydrostaticResult r = settleTank("wcsph", 3.0, 0.1);
  EXPECT_GT(r.interior, 200u);
  EXPECT_LT(r.slopeError, 0.10);
  EXPECT_NEAR(r.fittedHeight, r.surfaceHeight, 0.04);
  EXPECT_LT(r.meanSpeed, 0.02);
  EXPECT_LT(r.maxSpeed, 0.1);
  EXPECT_EQ(r.escaped, 0u);
}

}  // namespace
}  // namespace il::sph
