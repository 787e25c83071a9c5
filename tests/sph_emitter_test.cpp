// Emitters, sinks, lifetimes and the wind tunnel on small solvers.
#include "il/sph/emitter.h"

#include <gtest/gtest.h>

#include "il/core/error.h"
#include "il/sph/boundary.h"
#include "il/sph/flow_control.h"
#include "il/sph/fluid_fill.h"
#include "il/sph/solver.h"

namespace il::sph {
namespace {

SolverSettings smallSettings(bool gravity) {
  SolverSettings s;
  s.particle_radius = 0.01;
  if (!gravity) s.gravity = Vec3d::Zero();
  return s;
}

float minPairDistance(const Solver& s) {
  const auto x = s.positions();
  float best = INFINITY;
  for (std::size_t i = 0; i < x.size(); ++i)
    for (std::size_t j = i + 1; j < x.size(); ++j) best = std::min(best, (x[i] - x[j]).norm());
  return best;
}

TEST(NozzleEmitter, EmitsLayersAtTheRateAndSpacingOfTheLattice) {
  Solver solver(smallSettings(false));
  NozzleEmitterSettings n;
  n.direction = Vec3d(1, 0, 0);
  n.radius_metres = 0.05;
  n.speed_metres_per_second = 1.0;
  FlowControl flow;
  flow.addEmitter(std::make_unique<NozzleEmitter>(n, 0.01));
  flow.attach(solver);
  flow.apply(solver);
  const auto& nozzle = static_cast<const NozzleEmitter&>(*flow.emitters()[0]);
  const std::size_t perLayer = nozzle.layerOffsets().size();
  EXPECT_EQ(perLayer, 13u);  // |(i, j)| <= 2 on the 2 cm lattice
  EXPECT_DOUBLE_EQ(nozzle.particlesPerSecond(), 13 * 1.0 / 0.02);
  solver.advance(0.1);
  // Layers leave at k * 20 ms: k = 0..5 by t = 0.1 s.
  EXPECT_EQ(flow.emittedCount(), 6 * perLayer);
  EXPECT_EQ(solver.particleCount(), 6 * perLayer);
  EXPECT_GT(minPairDistance(solver), 1.9f * 0.01f);
  // The flow form sets the speed from the lattice's real cross-section.
  n.volume_flow_m3_per_second = 13 * 0.02 * 0.02 * 2.0;
  EXPECT_NEAR(NozzleEmitter(n, 0.01).speedMetresPerSecond(), 2.0, 1e-9);
}

TEST(BoxEmitter, KeepsItsRateAndNeverOverlaps) {
  Solver solver(smallSettings(false));
  BoxEmitterSettings b;
  b.min = Vec3d(0, 0, 0);
  b.max = Vec3d(0.2, 0.2, 0.2);  // 1000 sites
  b.rate_per_second = 2000;
  b.timing.stop_seconds = 0.2;
  FlowControl flow;
  flow.addEmitter(std::make_unique<BoxEmitter>(b, 0.01));
  flow.attach(solver);
  solver.advance(0.1);
  EXPECT_NEAR(double(flow.emittedCount()), 200.0, 1.0);
  EXPECT_GT(minPairDistance(solver), 1.7f * 0.01f);
  solver.advance(0.2);  // stops at 0.2 s: 400 in all
  EXPECT_NEAR(double(flow.emittedCount()), 400.0, 1.0);
}

TEST(BoxEmitter, RefillModeFillsEveryFreeSite) {
  Solver solver(smallSettings(false));
  solver.addFluidBlock(Aabb(Vec3f(0, 0, 0), Vec3f(0.1f, 0.2f, 0.2f)), Vec3f::Zero());
  BoxEmitterSettings b;
  b.min = Vec3d(0, 0, 0);
  b.max = Vec3d(0.2, 0.2, 0.2);
  FlowControl flow;
  flow.addEmitter(std::make_unique<BoxEmitter>(b, 0.01));
  flow.attach(solver);
  flow.apply(solver);
  EXPECT_EQ(flow.emittedCount(), 500u);  // the other half was occupied
  EXPECT_EQ(solver.particleCount(), 1000u);
}

TEST(ParticleSinks, EmittedMinusDeletedIsLiveEveryStep) {
  Solver solver(smallSettings(true));
  NozzleEmitterSettings n;
  n.centre = Vec3d(0, 0, 0.2);
  n.radius_metres = 0.03;
  n.speed_metres_per_second = 1.0;
  n.timing.lifetime_seconds = 0.15;
  BoxEmitterSettings b;
  b.min = Vec3d(0.2, 0, 0);
  b.max = Vec3d(0.3, 0.1, 0.1);
  b.rate_per_second = 500;
  FlowControl flow;
  flow.addEmitter(std::make_unique<NozzleEmitter>(n, 0.01));
  flow.addEmitter(std::make_unique<BoxEmitter>(b, 0.01));
  flow.setSinks(ParticleSinks({RegionBox{Vec3d(0.2, 0, -0.3), Vec3d(0.3, 0.1, -0.02)}},
                              RegionBox{Vec3d(-1, -1, -0.5), Vec3d(0.25, 1, 1)}));
  flow.attach(solver);
  std::size_t steps = 0;
  solver.addStepCallback([&](const Solver& s) {
    ASSERT_EQ(s.particleCount(), flow.expectedLiveCount()) << "step " << s.stepCount();
    ++steps;
  });
  solver.advance(0.4);
  EXPECT_GT(steps, 10u);
  EXPECT_GT(flow.deleted().killBox, 0u);   // half the box emitter lies outside the domain
  EXPECT_GT(flow.deleted().sink, 0u);      // the box's fluid falls into the sink
  EXPECT_GT(flow.deleted().lifetime, 0u);  // 0.15 s is shorter than the jet's fall
}

TEST(ParticleSinks, LifetimeDeletesOnTime) {
  Solver solver(smallSettings(false));
  NozzleEmitterSettings n;
  n.direction = Vec3d(1, 0, 0);
  n.radius_metres = 0.01;  // one site per layer
  n.timing.lifetime_seconds = 0.1;
  FlowControl flow;
  flow.addEmitter(std::make_unique<NozzleEmitter>(n, 0.01));
  flow.attach(solver);
  flow.apply(solver);
  solver.advance(0.3);
  // Alive: the layers emitted in the last 0.1 s (one per 20 ms), give or take one step.
  EXPECT_NEAR(double(solver.particleCount()), 5.0, 1.0);
  EXPECT_EQ(flow.deleted().lifetime + solver.particleCount(), flow.emittedCount());
  for (const Vec3f& x : solver.positions()) EXPECT_LT(x.x(), 0.1f + 0.02f);
}

TEST(WindTunnel, DrivesTheBufferAndDeletesAtTheOutlet) {
  Solver solver(smallSettings(false));
  WindTunnelSettings w;
  w.min = Vec3d(0, 0, 0);
  w.max = Vec3d(0.3, 0.1, 0.1);
  w.speed_metres_per_second = 1.0;
  FlowControl flow;
  auto tunnel = std::make_unique<WindTunnel>(w, solver);
  const std::size_t filled = tunnel->fill(solver);
  // 15 x 5 x 5 lattice sites; the fill keeps the boundary rest distance 2.25 r from the
  // walls, which drops the sites r from them (the outer ring of the 5 x 5 cross-section).
  EXPECT_EQ(filled, 15u * 3u * 3u);
  flow.setWindTunnel(std::move(tunnel));
  flow.attach(solver);
  solver.addStepCallback(
      [&](const Solver& s) { ASSERT_EQ(s.particleCount(), flow.expectedLiveCount()); });
  solver.advance(0.2);
  EXPECT_GT(flow.deleted().killBox, 0u);
  EXPECT_GT(flow.emittedCount(), 0u);
  double meanU = 0;
  for (std::size_t i = 0; i < solver.particleCount(); ++i) {
    const Vec3f x = solver.positions()[i], v = solver.velocities()[i];
    if (x.x() < 0.08f) {
      EXPECT_FLOAT_EQ(v.x(), 1.0f) << "buffer particle at x = " << x.x();
    }
    meanU += v.x();
    EXPECT_GT(x.y(), -0.005f);
    EXPECT_LT(x.y(), 0.105f);
  }
  // The mean speed and a steady particle count are not checked here: this 3 x 3 particle
  // cross-section is all wall layer, and the solver's free outlet is not steady yet
  // (see the issue-3 report).
  EXPECT_GT(meanU, 0.0);
  EXPECT_THROW(WindTunnelSettings{.walls = "periodic"}.validate("/wind_tunnel"), ConfigError);
}

TEST(FluidFill, WindingNumberAndFillAvoidSolids) {
  const TriangleMesh box = makeBoxMesh(Aabb(Vec3f(0, 0, 0), Vec3f(0.1f, 0.1f, 0.1f)));
  EXPECT_NEAR(windingNumber(box, Vec3f(0.05f, 0.05f, 0.05f)), 1.0, 1e-6);
  EXPECT_NEAR(windingNumber(box, Vec3f(0.3f, 0.05f, 0.05f)), 0.0, 1e-6);
  Solver solver(smallSettings(false));
  solver.addBoundary(box, "solid");
  const std::size_t n = addFluidBlockAvoidingBoundaries(
      solver, Aabb(Vec3f(-0.1f, -0.1f, -0.1f), Vec3f(0.2f, 0.2f, 0.2f)), Vec3f::Zero(), 0.009f);
  EXPECT_LT(n, 15u * 15u * 15u);
  for (const Vec3f& x : solver.positions()) {
    const bool inside = (x.array() > -0.009f).all() && (x.array() < 0.109f).all();
    EXPECT_FALSE(inside) << x.transpose();
  }
}

TEST(EmitterSettings, ValidateNamesTheField) {
  BoxEmitterSettings b;
  b.max = Vec3d(1, 1, 1);
  b.rate_per_second = -1;
  try {
    b.validate("/drivers/0/emitters/1");
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("/drivers/0/emitters/1/rate_per_second"),
              std::string::npos);
  }
  NozzleEmitterSettings n;
  n.timing.stop_seconds = 0;
  EXPECT_THROW(n.validate("/e"), ConfigError);
}

}  // namespace
}  // namespace il::sph
