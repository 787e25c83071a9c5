// The two viscosity models against fields whose answer is known: the standard model's
// SPH Laplacian on a quadratic shear flow (against a brute-force lattice sum, and nu
// Laplacian(v) as the support grows), zero for a uniform
// translation and a rigid rotation, wall friction only where asked for, and the explicit
// scheme's time-step limit.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <unordered_map>
#include <vector>

#include "il/core/error.h"
#include "il/sph/boundary.h"
#include "il/sph/kernels.h"
#include "il/sph/solver.h"
#include "sph_test_util.h"

namespace il::sph {
namespace {

// NoPressure isolates the viscous force: with no gravity either, one step changes a
// particle's velocity by dt times its viscous acceleration alone.
using test_util::registryWithNoPressure;

constexpr float kRadius = 0.01f;

SolverSettings standardSettings(double nu, double boundaryNu = 0) {
  SolverSettings s;
  s.particle_radius = kRadius;
  s.pressure_solver = "none";
  s.gravity = Vec3d::Zero();
  s.viscosity_model = "standard";
  s.viscosity = nu;
  s.boundary_viscosity = boundaryNu;
  s.boundary_correction = false;
  return s;
}

// Viscous accelerations of one step, by particle id, for initial velocities field(x).
template <class Field>
std::unordered_map<ParticleId, std::pair<Vec3f, Vec3f>> accelerationsOf(Solver& solver,
                                                                        Field field) {
  std::unordered_map<ParticleId, Vec3f> before;
  for (std::size_t i = 0; i < solver.particleCount(); ++i) {
    solver.mutableVelocities()[i] = field(solver.positions()[i]);
    before[solver.ids()[i]] = solver.velocities()[i];
  }
  std::unordered_map<ParticleId, Vec3f> start;
  for (std::size_t i = 0; i < solver.particleCount(); ++i)
    start[solver.ids()[i]] = solver.positions()[i];
  const double dt = solver.step();
  std::unordered_map<ParticleId, std::pair<Vec3f, Vec3f>> out;  // id -> (x at start, a)
  for (std::size_t i = 0; i < solver.particleCount(); ++i) {
    const ParticleId id = solver.ids()[i];
    out[id] = {start[id], (solver.velocities()[i] - before[id]) / float(dt)};
  }
  return out;
}

// A 30^3 lattice block. "Interior" particles are further than two support radii from its
// faces: their neighbours have the rest density (m_j / rho_j = V_j) and full neighbourhoods.
constexpr float kBlock = 0.6f;
bool interior(const Vec3f& x, float h) {
  return (x.array() > 2 * h).all() && (x.array() < kBlock - 2 * h).all();
}

// The operator on an infinite lattice of spacing 2r, summed by brute force over every
// lattice site in reach with the kernel alone (no solver, no neighbour lists): the x
// acceleration at the origin for v = (c z^2, 0, 0), V_j = 1 / sum W (the solver's volume).
double latticeReference(double supportFactor, double nu, double c) {
  const float spacing = 2 * kRadius, h = float(supportFactor) * kRadius;
  const CubicSplineKernel kernel(h);
  const int reach = int(std::ceil(supportFactor / 2)) + 1;
  double wSum = 0;
  std::vector<Vec3f> sites;
  for (int z = -reach; z <= reach; ++z)
    for (int y = -reach; y <= reach; ++y)
      for (int x = -reach; x <= reach; ++x) {
        const Vec3f p = Vec3f(float(x), float(y), float(z)) * spacing;
        wSum += kernel.W(p);
        if (x != 0 || y != 0 || z != 0) sites.push_back(p);
      }
  double ax = 0;
  for (const Vec3f& xj : sites) {
    const Vec3f xij = -xj;                               // x_i = 0
    const Vec3f vij(float(-c * xj.z() * xj.z()), 0, 0);  // v_i = 0
    const double s = vij.dot(xij) / (xij.squaredNorm() + 0.01 * h * h);
    ax += s * kernel.gradW(xij).x();
  }
  return 10 * nu * ax / wSum;
}

// Mean x acceleration of the block's interior particles for v = (c (z - z0)^2, 0, 0),
// whose Laplacian is (2c, 0, 0) everywhere; y and z must stay zero.
double interiorShearAcceleration(double supportFactor, double nu, double c) {
  SolverSettings s = standardSettings(nu);
  s.support_factor = supportFactor;
  Solver solver(s, registryWithNoPressure());
  solver.addFluidBlock(Aabb(Vec3f::Zero(), Vec3f::Constant(kBlock)), Vec3f::Zero());
  const float z0 = 0.5f * kBlock;
  const auto a = accelerationsOf(
      solver, [&](const Vec3f& x) { return Vec3f(float(c) * (x.z() - z0) * (x.z() - z0), 0, 0); });
  const float h = float(solver.settings().supportRadius());
  double sum = 0, spread = 0;
  int n = 0;
  for (const auto& [id, xa] : a) {
    if (!interior(xa.first, h)) continue;
    sum += xa.second.x();
    ++n;
    EXPECT_NEAR(xa.second.y(), 0, 1e-3 * 2 * c * nu) << "particle " << id;
    EXPECT_NEAR(xa.second.z(), 0, 1e-3 * 2 * c * nu) << "particle " << id;
  }
  EXPECT_GT(n, 100);
  const double mean = sum / n;
  for (const auto& [id, xa] : a)
    if (interior(xa.first, h)) spread = std::max(spread, std::abs(xa.second.x() - mean));
  EXPECT_LT(spread, 1e-3 * std::abs(mean)) << "a quadratic field gives every interior "
                                              "particle the same acceleration";
  return mean;
}

TEST(ViscosityStandard, MatchesTheLatticeSumAndConvergesToTheLaplacian) {
  const double nu = 1e-3, c = 2, laplacian = 2 * c * nu;
  // Support 4 r (two lattice spacings, SPlisHSPlasH's default): the operator gives 0.70 of
  // nu Laplacian(v) on a lattice, in the solver as in the brute-force sum; the continuum
  // form holds as the support grows (0.94 at 6 r, 0.96 at 8 r).
  for (const double factor : {4.0, 6.0, 8.0}) {
    const double solver = interiorShearAcceleration(factor, nu, c);
    EXPECT_NEAR(solver, latticeReference(factor, nu, c), 1e-4 * laplacian) << factor;
    if (factor == 4.0) {
      EXPECT_NEAR(solver / laplacian, 0.698, 0.005);
    } else {
      EXPECT_NEAR(solver / laplacian, 1.0, 0.07) << factor;
    }
  }
}

TEST(ViscosityStandard, LeavesTranslationAndRigidRotationAlone) {
  Solver solver(standardSettings(1e-2), registryWithNoPressure());
  solver.addFluidBlock(Aabb(Vec3f::Zero(), Vec3f::Constant(kBlock)), Vec3f::Zero());
  const Vec3f omega(0.3f, -1.f, 2.f), centre = Vec3f::Constant(0.5f * kBlock), u(1, 2, 3);
  const auto a =
      accelerationsOf(solver, [&](const Vec3f& x) { return Vec3f(u + omega.cross(x - centre)); });
  // A shear of the same size for scale: |a| ~ nu |omega| / spacing^2 ~ 50 m/s^2.
  for (const auto& [id, xa] : a) EXPECT_LT(xa.second.norm(), 1e-3f) << "particle " << id;
}

// A 3-layer slab of fluid sliding along a floor at 1 m/s: the wall slows it only with
// boundary viscosity; a floor moving under resting fluid drags it along.
float meanSlipAcceleration(double boundaryNu, const Vec3f& fluidVelocity,
                           const Vec3f& floorVelocity, const std::string& model = "particles") {
  SolverSettings s = standardSettings(1e-3, boundaryNu);
  s.boundary_model = model;
  Solver solver(s, registryWithNoPressure());
  solver.addBoundary(makeBoxMesh(Aabb(Vec3f(-1, -1, -0.1f), Vec3f(1, 1, 0))), "floor");
  solver.setBoundaryTransform(0, Affine3f::Identity(), floorVelocity, Vec3f::Zero());
  solver.addFluidBlock(Aabb(Vec3f(-0.2f, -0.2f, 0), Vec3f(0.2f, 0.2f, 0.06f)), Vec3f::Zero());
  const auto a = accelerationsOf(solver, [&](const Vec3f&) { return fluidVelocity; });
  double sum = 0;
  int n = 0;
  for (const auto& [id, xa] : a) {
    if (xa.first.z() > 0.03f) continue;  // the layers within reach of the floor
    sum += xa.second.x();
    ++n;
  }
  return float(sum / n);
}

TEST(ViscosityStandard, WallFrictionOnlyWithBoundaryViscosity) {
  const Vec3f slide(1, 0, 0);
  EXPECT_NEAR(meanSlipAcceleration(0, slide, Vec3f::Zero()), 0.f, 1e-4f);
  const float braking = meanSlipAcceleration(1e-3, slide, Vec3f::Zero());
  EXPECT_LT(braking, -0.05f) << "sliding fluid is slowed by the wall";
  // Galilean: fluid at rest on a floor moving at -1 m/s feels the same relative slip.
  EXPECT_NEAR(meanSlipAcceleration(1e-3, Vec3f::Zero(), -slide), braking, 1e-3f * -braking);
  // Twice the viscosity, twice the friction.
  EXPECT_NEAR(meanSlipAcceleration(2e-3, slide, Vec3f::Zero()), 2 * braking, 1e-3f * -braking);
}

// The distance boundary model's wall friction (the same sum integrated over the wall's
// half-space, WallIntegrals::frictionNormal, at the solid's packing) has the same
// properties, and about the particle wall's strength for the same boundary_viscosity.
// Measured on this slab: 0.71 times (-0.131 against -0.183 m/s^2); the bounds guard that
// figure, which docs/scene_format.md gives users. (Session 9's solid began 1.25 r in front
// of the mesh at the fluid's packing: 4.3 times.)
TEST(ViscosityStandard, DistanceWallFrictionBehavesLikeTheParticleWall) {
  const Vec3f slide(1, 0, 0);
  EXPECT_NEAR(meanSlipAcceleration(0, slide, Vec3f::Zero(), "distance"), 0.f, 1e-4f);
  const float particles = meanSlipAcceleration(1e-3, slide, Vec3f::Zero());
  const float braking = meanSlipAcceleration(1e-3, slide, Vec3f::Zero(), "distance");
  std::printf("wall friction: particles %.4f, distance %.4f m/s^2\n", particles, braking);
  EXPECT_LT(braking, -0.05f) << "sliding fluid is slowed by the wall";
  EXPECT_NEAR(meanSlipAcceleration(1e-3, Vec3f::Zero(), -slide, "distance"), braking,
              1e-3f * -braking);
  EXPECT_NEAR(meanSlipAcceleration(2e-3, slide, Vec3f::Zero(), "distance"), 2 * braking,
              1e-3f * -braking);
  EXPECT_GT(braking / particles, 0.65f);
  EXPECT_LT(braking / particles, 0.78f);
}

TEST(ViscosityStandard, LimitsTheTimeStepLikeAnExplicitDiffusion) {
  const double nu = 0.5;  // a syrup: 0.6 r^2 / nu = 1.2e-4 s at r = 1 cm, under the CFL step
  Solver solver(standardSettings(nu), registryWithNoPressure());
  solver.addFluidBlock(Aabb(Vec3f::Zero(), Vec3f::Constant(0.1f)), Vec3f::Zero());
  EXPECT_NEAR(solver.step(), 0.6 * kRadius * kRadius / nu, 1e-9);
}

// Shear modes at the lattice's highest wave vector k = (0, 1, 1) pi / 2r (signs alternating
// along y and z). The operator's Fourier symbol there, summed over the lattice by numpy
// (docs/sph.md), is diag(1.1358, 2.8635, 2.8635) nu / r^2: the velocity (0, 1, -1) / sqrt 2,
// across k, is the fastest-growing shear mode of all k. One forward Euler step multiplies a
// mode by 1 - lambda dt: -0.72 for it at the solver's limit 0.6 r^2 / nu, which decays.
double shearModeGrowth(const Vec3f& direction, double expectedLambda) {
  const double nu = 0.05;
  Solver solver(standardSettings(nu), registryWithNoPressure());
  solver.addFluidBlock(Aabb(Vec3f::Zero(), Vec3f::Constant(kBlock)), Vec3f::Zero());
  const float spacing = 2 * kRadius, amplitude = 1e-3f;  // slow: the viscous limit binds
  auto sign = [&](const Vec3f& x) {
    const long j = std::lround(x.y() / spacing - 0.5), k = std::lround(x.z() / spacing - 0.5);
    return ((j + k) % 2 == 0) ? 1.f : -1.f;
  };
  const auto a = accelerationsOf(
      solver, [&](const Vec3f& x) { return Vec3f(amplitude * sign(x) * direction); });
  const double dt = solver.lastStats().timeStepSeconds;
  EXPECT_NEAR(dt, 0.6 * kRadius * kRadius / nu, 1e-9);
  const float h = float(solver.settings().supportRadius());
  double worst = 0;
  int checked = 0;
  for (const auto& [id, xa] : a) {
    if (!interior(xa.first, h)) continue;
    const double growth = 1 + dt * xa.second.dot(direction) / (amplitude * sign(xa.first));
    worst =
        std::max(worst, std::abs(growth - (1 - dt * expectedLambda * nu / (kRadius * kRadius))));
    ++checked;
  }
  EXPECT_GT(checked, 100);
  EXPECT_LT(worst, 2e-3);
  return 1 - 0.6 * expectedLambda;
}

TEST(ViscosityStandard, TheStepLimitKeepsTheFastestShearModeDecaying) {
  const double fastest = shearModeGrowth(Vec3f(0, 1, -1).normalized(), 2.8635);
  EXPECT_GT(fastest, -1.0) << "the step limit lets the fastest shear mode grow";
  EXPECT_LT(shearModeGrowth(Vec3f(1, 0, 0), 1.1358), 1.0);
}

TEST(ViscositySettings, EachModelChecksItsOwnRange) {
  SolverSettings s;
  s.viscosity = 2;  // fine as m^2/s, not as an XSPH coefficient
  EXPECT_THROW(s.validate("/sph"), ConfigError);
  s.viscosity_model = "standard";
  EXPECT_NO_THROW(s.validate("/sph"));
  s.boundary_viscosity = -1;
  EXPECT_THROW(s.validate("/sph"), ConfigError);
  s = SolverSettings{};
  s.boundary_viscosity = 0.01;  // acts only with the standard model: an error, not ignored
  try {
    s.validate("/sph");
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("/sph/boundary_viscosity"), std::string::npos);
  }
  s = SolverSettings{};
  s.viscosity_model = "artificial";
  EXPECT_THROW(s.validate("/sph"), ConfigError);
}

}  // namespace
}  // namespace il::sph
