// The SPH memory budget: the model's bytes per particle against Solver::memoryUsage() on
// real solver states, and scenes that cannot fit refused before they are allocated.
#include "il/sph/memory_budget.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstdio>

#include "il/core/error.h"
#include "il/core/system_memory.h"
#include "il/drivers/sph_driver.h"
#include "il/sph/boundary.h"
#include "il/sph/solver.h"

namespace il::sph {
namespace {

using ::testing::HasSubstr;

double solverBytes(const Solver& s) {
  const Solver::MemoryUsage m = s.memoryUsage();
  return double(m.fluidBytes + m.boundaryBytes + m.neighborBytes);
}

/// The model's steady state (without the peak factor) against what the solver holds after
/// a few steps of a block settling in a tank, for two support radii.
TEST(SphMemory, ModelMatchesTheSolversArrays) {
  for (const double support : {4.0, 3.0}) {
    SolverSettings s;
    s.particle_radius = 0.0125;
    s.support_factor = support;
    Solver solver(s);
    solver.addBoundary(makeBoxMesh(Aabb(Vec3f(0, 0, 0), Vec3f(1.f, 0.6f, 0.8f))), "tank");
    solver.addFluidBlock(Aabb(Vec3f(0, 0, 0), Vec3f(0.5f, 0.6f, 0.5f)), Vec3f::Zero());
    for (int i = 0; i < 3; ++i) solver.step();
    const double fluid = double(solver.particleCount());
    const double boundary = double(solver.boundaryPositions().size());
    const double model = fluid * fluidBytesPerParticle(s) + boundary * boundaryBytesPerParticle();
    const double actual = solverBytes(solver);
    std::printf(
        "h = %g r: %.0f fluid, %.0f boundary particles; model %.0f B, solver %.0f B "
        "(%.2f)\n",
        support, fluid, boundary, model, actual, model / actual);
    EXPECT_GT(model / actual, 0.75);
    EXPECT_LT(model / actual, 1.33);
    // The boundary estimate from the mesh's area against the sampler's count.
    const double estimated = boundaryParticleEstimate(
        makeBoxMesh(Aabb(Vec3f(0, 0, 0), Vec3f(1.f, 0.6f, 0.8f))), s.particle_radius);
    EXPECT_NEAR(estimated / boundary, 1.0, 0.1);
  }
}

TEST(SphMemory, LatticeCountsAreTheFillsAndDoNotOverflow) {
  SolverSettings s;
  s.particle_radius = 0.0125;
  Solver solver(s);
  const Aabb box(Vec3f(0, 0, 0), Vec3f(0.5f, 0.3f, 0.25f));
  EXPECT_EQ(latticeSiteCount(box, s.particle_radius),
            double(solver.addFluidBlock(box, Vec3f::Zero())));
  // 10 km at 1 micrometre: (5e9)^3 = 1.25e29 sites, far past size_t.
  EXPECT_NEAR(latticeSiteCount(Aabb(Vec3f(0, 0, 0), Vec3f(1e4f, 1e4f, 1e4f)), 1e-6) / 1.25e29, 1.0,
              1e-3);
  EXPECT_EQ(formatCount(59319), "59319");
  EXPECT_EQ(formatCount(3.2e7), "3.2e+07");
}

TEST(SphMemory, FluidBlockBeyondTheLimitIsRefusedBeforeAllocation) {
  SolverSettings s;
  s.particle_radius = 0.005;
  s.memory_limit_gib = 0.01;  // 10 MiB: about 4,000 particles
  Solver solver(s);
  try {
    solver.addFluidBlock(Aabb(Vec3f(0, 0, 0), Vec3f(1, 1, 1)), Vec3f::Zero());  // 10^6 sites
    FAIL() << "no error";
  } catch (const ConfigError& e) {
    EXPECT_THAT(e.what(), HasSubstr("a fluid block of 1000000 lattice sites needs about"));
    EXPECT_THAT(e.what(), HasSubstr("more than the 10 MiB the solver's memory_limit_gib"));
    EXPECT_THAT(e.what(), HasSubstr("r = 0.005 m"));
  }
  EXPECT_EQ(solver.particleCount(), 0u);
  // A smaller block fits.
  EXPECT_GT(solver.addFluidBlock(Aabb(Vec3f(0, 0, 0), Vec3f(0.1f, 0.1f, 0.1f)), Vec3f::Zero()), 0u);
}

TEST(SphMemory, AbsurdScenesAreRefusedAgainstTheMachinesMemory) {
  ASSERT_GT(availableMemoryBytes(), 0u) << "/proc/meminfo unreadable";
  SolverSettings s;
  s.particle_radius = 1e-4;  // a 1 m block: 1.25e11 sites, terabytes
  Solver solver(s);
  try {
    solver.addFluidBlock(Aabb(Vec3f(0, 0, 0), Vec3f(1, 1, 1)), Vec3f::Zero());
    FAIL() << "no error";
  } catch (const ConfigError& e) {
    EXPECT_THAT(e.what(), HasSubstr("1.25e+11 lattice sites"));
    EXPECT_THAT(e.what(), HasSubstr("available on this machine"));
  }
  // A 100 m tank at the same radius: 4e12 boundary particles, refused before sampling.
  try {
    solver.addBoundary(makeBoxMesh(Aabb(Vec3f(0, 0, 0), Vec3f(100, 100, 100))), "hangar");
    FAIL() << "no error";
  } catch (const ConfigError& e) {
    EXPECT_THAT(e.what(), HasSubstr("boundary 'hangar' (12 triangles, 60000 m^2) needs about"));
  }
  EXPECT_EQ(solver.boundaryCount(), 0u);
}

TEST(SphMemory, DriverRefusesTheWholeSceneBeforeSamplingAnything) {
  // The dam break at r = 1 mm: the tank alone is 2e7 boundary particles, 84 s of sampling
  // before the block was refused; the driver adds the scene up first.
  drivers::SphDriverSettings d;
  d.solver.particle_radius = 0.001;
  d.fluid_blocks.push_back({Vec3d(0, 0, 0), Vec3d(1, 1, 1), Vec3d::Zero()});
  std::vector<drivers::SphBoundaryMesh> walls{
      {"tank", makeBoxMesh(Aabb(Vec3f(0, 0, 0), Vec3f(4, 1.5f, 3))), true}};
  try {
    drivers::SphDriver driver(d, walls);
    FAIL() << "no error";
  } catch (const ConfigError& e) {
    EXPECT_THAT(e.what(), HasSubstr("the scene at t = 0 needs about"));
    EXPECT_THAT(e.what(), HasSubstr("1.25e+08 fluid and 2e+07 boundary particles"));
  }
}

TEST(SphMemory, EmittedFluidGrowingPastTheLimitStopsTheRun) {
  SolverSettings s;
  s.particle_radius = 0.01;
  s.memory_limit_gib = 0.01;
  Solver solver(s);
  solver.addBoundary(makeBoxMesh(Aabb(Vec3f(0, 0, 0), Vec3f(0.4f, 0.4f, 0.4f))), "tank");
  solver.addFluidBlock(Aabb(Vec3f(0, 0, 0), Vec3f(0.2f, 0.2f, 0.1f)), Vec3f::Zero());
  solver.step();
  try {
    for (int i = 0; i < 100000; ++i) {
      solver.addParticle(Vec3f(0.2f, 0.2f, 0.3f) + Vec3f(0, 0, 1e-6f * float(i)), Vec3f::Zero());
    }
    FAIL() << "no error";
  } catch (const RuntimeFailure& e) {
    EXPECT_THAT(e.what(), HasSubstr("a fluid of"));
    EXPECT_THAT(e.what(), HasSubstr("memory_limit_gib"));
  }
  // Refused at a check: the fluid is below the limit's particle count plus one interval.
  const double perParticle = 2.0 * fluidBytesPerParticle(s);
  EXPECT_LT(double(solver.particleCount()), 0.01 * (1 << 30) / perParticle + 4096);
}

TEST(SphMemory, LimitMustBeFiniteAndNotNegative) {
  SolverSettings s;
  s.memory_limit_gib = -1;
  try {
    s.validate("/drivers/0/solver");
    FAIL() << "no error";
  } catch (const ConfigError& e) {
    EXPECT_THAT(e.what(), HasSubstr("/drivers/0/solver/memory_limit_gib"));
  }
}

}  // namespace
}  // namespace il::sph
