// Validation of the DFSPH solver's convergence and of the boundary's tightness:
// - every step of a collapsing column ends its constant-density solve below the configured
//   mean density error (StepStats), within the iteration bound;
// - fluid poured by a nozzle into a cup (scenes::makeCup), and fluid dropped into a cup
//   built as a triangle soup of overlapping boxes with duplicated vertices and mixed
//   winding, stays inside: after it settles no particle is outside the cup's outer hull,
//   none below its bottom and none inside its walls (exact zero).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <string>

#include "il/core/mesh.h"
#include "il/scenes/procedural.h"
#include "il/sph/boundary.h"
#include "il/sph/emitter.h"
#include "il/sph/flow_control.h"
#include "il/sph/solver.h"

namespace il::sph {
namespace {

TEST(DfsphConvergence, EveryDensitySolveReachesTheConfiguredTolerance) {
  SolverSettings s;
  s.particle_radius = 0.01;
  Solver solver(s);
  // A 3D dam break: a 0.15 x 0.2 x 0.3 m column collapsing into a 0.6 m long tank.
  solver.addBoundary(makeBoxMesh(Aabb(Vec3f(0, 0, 0), Vec3f(0.6f, 0.2f, 0.4f))), "tank");
  const std::size_t n =
      solver.addFluidBlock(Aabb(Vec3f(0, 0, 0), Vec3f(0.15f, 0.2f, 0.3f)), Vec3f::Zero());
  ASSERT_GT(n, 500u);
  std::size_t steps = 0, overTolerance = 0, atIterationCap = 0, capped = 0;
  double worst = 0, sum = 0, maxSpeed = 0;
  int maxIterations = 0;
  solver.addStepCallback([&](const Solver& sv) {
    const StepStats& st = sv.lastStats();
    ++steps;
    worst = std::max(worst, st.densityErrorPercent);
    sum += st.densityErrorPercent;
    maxIterations = std::max(maxIterations, st.pressureIterations);
    maxSpeed = std::max(maxSpeed, st.maxSpeedMetresPerSecond);
    if (st.densityErrorPercent > s.density_error_percent) ++overTolerance;
    if (st.pressureIterations >= s.max_iterations) ++atIterationCap;
    capped += st.cappedParticles;
  });
  solver.advance(0.5);  // the surge reaches the far wall at about 0.35 s
  std::printf(
      "[dfsph dam break] %zu particles, %zu steps: density error mean %.5f %%, worst %.5f %% "
      "(tolerance %.3f %%); max iterations %d; steps over tolerance %zu, at the iteration cap "
      "%zu; capped particle-steps %zu; max speed %.3f m/s\n",
      n, steps, sum / double(std::max<std::size_t>(steps, 1)), worst, s.density_error_percent,
      maxIterations, overTolerance, atIterationCap, capped, maxSpeed);
  EXPECT_GT(steps, 50u);
  EXPECT_GT(maxSpeed, 1.0);  // the column really collapsed
  EXPECT_EQ(overTolerance, 0u);
  EXPECT_EQ(atIterationCap, 0u);
  EXPECT_LE(worst, s.density_error_percent);
}

struct LeakCounts {
  std::size_t particles = 0, outsideHull = 0, belowBottom = 0, inWall = 0, outsideCavity = 0;
  double meanSpeed = 0, maxSpeed = 0;
};

void printLeaks(const char* what, const LeakCounts& c) {
  std::printf(
      "[%s] %zu particles: outside the outer hull %zu, below the bottom %zu, inside the walls "
      "%zu, outside the cavity %zu; mean speed %.4f m/s, max %.4f m/s\n",
      what, c.particles, c.outsideHull, c.belowBottom, c.inWall, c.outsideCavity, c.meanSpeed,
      c.maxSpeed);
}

/// Every particle in the cavity, and the fluid at rest.
void expectInsideAndSettled(const LeakCounts& c) {
  EXPECT_EQ(c.outsideHull, 0u);
  EXPECT_EQ(c.belowBottom, 0u);
  EXPECT_EQ(c.inWall, 0u);
  EXPECT_EQ(c.outsideCavity, 0u);
  EXPECT_LT(c.meanSpeed, 0.05);  // settled
}

void addSpeeds(const Solver& solver, LeakCounts& c) {
  c.particles = solver.particleCount();
  for (const Vec3f& v : solver.velocities()) {
    c.meanSpeed += double(v.norm()) / double(std::max<std::size_t>(c.particles, 1));
    c.maxSpeed = std::max(c.maxSpeed, double(v.norm()));
  }
}

// Both boundary models (SolverSettings::boundary_model) must hold the fluid.
class CupLeak : public ::testing::TestWithParam<const char*> {};

TEST_P(CupLeak, NozzlePourIntoTheCupStaysInside) {
  SolverSettings s;
  s.particle_radius = 0.01;
  s.boundary_model = GetParam();
  Solver solver(s);
  // The builtin cup: 0.15 m outer radius, 0.25 m tall, 0.02 m (2r) walls and bottom.
  const float outer = 0.15f, height = 0.25f, thickness = 0.02f, inner = outer - thickness;
  solver.addBoundary(scenes::makeCup(outer, height, thickness), "cup");
  NozzleEmitterSettings nozzle;
  nozzle.centre = Vec3d(0.03, 0, 0.12);  // inside the cup, off its axis
  nozzle.direction = Vec3d(0, 0, -1);
  nozzle.radius_metres = 0.05;
  nozzle.speed_metres_per_second = 0.8;  // about 1.6 m/s at the bottom
  nozzle.timing.stop_seconds = 0.8;
  FlowControl flow;
  flow.addEmitter(std::make_unique<NozzleEmitter>(nozzle, s.particle_radius));
  flow.attach(solver);
  solver.advance(3.3);  // 0.8 s of pouring, 2.5 s of settling
  ASSERT_GT(solver.particleCount(), 400u);
  EXPECT_EQ(solver.particleCount(), flow.expectedLiveCount());
  LeakCounts c;
  for (const Vec3f& x : solver.positions()) {
    const float rxy = std::hypot(x.x(), x.y());
    if (rxy > outer) ++c.outsideHull;
    if (x.z() < 0.f) ++c.belowBottom;
    if ((rxy > inner && rxy <= outer && x.z() >= 0.f && x.z() <= height) ||
        (rxy <= inner && x.z() >= 0.f && x.z() < thickness))
      ++c.inWall;
    if (!(rxy < inner && x.z() > thickness)) ++c.outsideCavity;
  }
  addSpeeds(solver, c);
  printLeaks((std::string("nozzle into makeCup, ") + GetParam()).c_str(), c);
  expectInsideAndSettled(c);
}

// A cup of five overlapping boxes appended into one mesh: each box keeps its own vertices
// (duplicated where boxes meet), the walls overlap the floor (faces inside the solid), and
// every other box has inverted winding.
TriangleMesh makeSoupCup(float innerWidth, float height, float thickness) {
  const float w = innerWidth + 2 * thickness;
  TriangleMesh m = makeBoxMesh(Aabb(Vec3f(0, 0, 0), Vec3f(w, w, thickness)));  // floor
  m.append(makeBoxMesh(Aabb(Vec3f(0, 0, 0), Vec3f(thickness, w, height)), true));
  m.append(makeBoxMesh(Aabb(Vec3f(w - thickness, 0, 0), Vec3f(w, w, height))));
  m.append(makeBoxMesh(Aabb(Vec3f(0, 0, 0), Vec3f(w, thickness, height)), true));
  m.append(makeBoxMesh(Aabb(Vec3f(0, w - thickness, 0), Vec3f(w, w, height))));
  return m;
}

TEST_P(CupLeak, BlockDroppedIntoATriangleSoupCupStaysInside) {
  SolverSettings s;
  s.particle_radius = 0.01;
  s.boundary_model = GetParam();
  Solver solver(s);
  const float innerWidth = 0.24f, height = 0.3f, t = 0.02f, w = innerWidth + 2 * t;
  solver.addBoundary(makeSoupCup(innerWidth, height, t), "soup cup");
  // Falls 0.08 m onto the floor (about 1.3 m/s at impact).
  const std::size_t n = solver.addFluidBlock(
      Aabb(Vec3f(t, t, t + 0.08f), Vec3f(w - t, w - t, t + 0.22f)), Vec3f::Zero());
  ASSERT_GT(n, 500u);
  solver.advance(2.5);
  LeakCounts c;
  for (const Vec3f& x : solver.positions()) {
    if (x.x() < 0 || x.x() > w || x.y() < 0 || x.y() > w) ++c.outsideHull;
    if (x.z() < 0) ++c.belowBottom;
    const bool cavity = x.x() > t && x.x() < w - t && x.y() > t && x.y() < w - t && x.z() > t;
    if (!cavity) ++c.outsideCavity;
    if (!cavity && x.x() >= 0 && x.x() <= w && x.y() >= 0 && x.y() <= w && x.z() >= 0 &&
        x.z() <= height)
      ++c.inWall;
  }
  addSpeeds(solver, c);
  printLeaks((std::string("block into soup cup, ") + GetParam()).c_str(), c);
  expectInsideAndSettled(c);
}

INSTANTIATE_TEST_SUITE_P(BoundaryModels, CupLeak, ::testing::Values("particles", "distance"));

}  // namespace
}  // namespace il::sph
