// The half-space integrals of the distance boundary model against brute-force sums over
// a fine lattice of the solid, for both kernels, and their use by the solver: a fluid
// layer at rest on a wall of each model.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <string>

#include "il/sph/boundary.h"
#include "il/sph/solver.h"
#include "il/sph/wall_integrals.h"

namespace il::sph {
namespace {

struct BruteForce {
  double density = 0, normal = 0, tangential = 0;
};

// The solid z < -s seen from the origin, summed over cells of side h / 60 whose layers
// start at the plane.
BruteForce bruteForce(const Kernel& kernel, double s) {
  const double h = kernel.supportRadius(), step = h / 60, eps = 0.01 * h * h;
  const int m = 61;
  BruteForce b;
  for (int iz = 0;; ++iz) {
    const double z = -s - (iz + 0.5) * step;
    if (z < -h) break;
    for (int iy = -m; iy <= m; ++iy)
      for (int ix = -m; ix <= m; ++ix) {
        const double x = (ix + 0.5) * step, y = (iy + 0.5) * step;
        const double t = std::sqrt(x * x + y * y + z * z);
        if (t >= h) continue;
        const double v = step * step * step;
        b.density += v * kernel.W(float(t));
        const double g = v * kernel.gradScale(float(t)) / (t * t + eps);
        b.normal += g * z * z;
        b.tangential += g * x * x;
      }
  }
  return b;
}

TEST(WallIntegrals, MatchBruteForceSumsOverTheHalfSpace) {
  for (const std::string name : {"cubic_spline", "wendland_c2"}) {
    const float r = 0.01f, h = 4 * r;
    const Kernel kernel(name, h);
    const WallIntegrals wall(kernel, 2 * r);
    EXPECT_NEAR(wall.density(0.f), 0.5, 1e-4) << name;
    EXPECT_NEAR(wall.density(-h), 1.0, 1e-4) << name;
    EXPECT_EQ(wall.density(h), 0.f) << name;
    EXPECT_EQ(wall.density(2 * h), 0.f) << name;
    for (const float s : {-2.5f * r, -r, 0.f, 0.7f * r, 1.5f * r, 2.5f * r, 3.5f * r}) {
      const BruteForce b = bruteForce(kernel, s);
      EXPECT_NEAR(wall.density(s), b.density, 2e-3) << name << " s " << s;
      EXPECT_NEAR(wall.density(s) + wall.density(-s), 1.0, 1e-4) << name << " s " << s;
      // The slope is the derivative of the density (central difference of the table).
      const float ds = 1e-4f * h;
      EXPECT_NEAR(wall.densitySlope(s), (wall.density(s - ds) - wall.density(s + ds)) / (2 * ds),
                  2e-3 * wall.densitySlope(0.f))
          << name << " s " << s;
      const double scale = std::abs(bruteForce(kernel, 0).normal);
      EXPECT_NEAR(wall.frictionNormal(s), b.normal, 5e-3 * scale) << name << " s " << s;
      EXPECT_NEAR(wall.frictionTangential(s), b.tangential, 5e-3 * scale) << name << " s " << s;
      // The cap of the support ball beyond the plane, in lattice sites of spacing 2r.
      const double cap = std::numbers::pi * (h - s) * (h - s) * (2 * h + s) / 3;
      EXPECT_NEAR(wall.neighbourCount(s), cap / std::pow(2 * r, 3), 1e-3) << name << " s " << s;
    }
  }
}

// A shallow layer in a box tank: under both models the bottom layer settles within a
// radius of the rest distance (boundary_rest_distance_factor r = 2.25 r), where the fill
// put it. Measured: 1.89 r (particles) and 2.34 r (distance), the lowest particle at 1.50
// and 2.20 r: the column's weight presses the layer into the Akinci layer's density
// gradient; the distance model's packed solid is stiffer (session 9's, 1.25 r in front of
// the mesh at the fluid's packing, let it sink to 1.58 r).
TEST(WallIntegrals, BottomLayerRestsAtTheRestDistanceUnderBothModels) {
  for (const std::string model : {"particles", "distance"}) {
    SolverSettings s;
    s.particle_radius = 0.01;
    s.boundary_model = model;
    Solver solver(s);
    solver.addBoundary(makeBoxMesh(Aabb(Vec3f(0, 0, 0), Vec3f(0.2f, 0.2f, 0.2f))), "tank");
    solver.addFluidBlock(Aabb(Vec3f(0, 0, 0), Vec3f(0.2f, 0.2f, 0.08f)), Vec3f::Zero());
    solver.advance(1.0);
    float lowest = 1.f;
    for (const Vec3f& x : solver.positions()) lowest = std::min(lowest, x.z());
    double sum = 0;
    std::size_t count = 0;
    for (const Vec3f& x : solver.positions())
      if (x.z() < lowest + 0.01f) sum += x.z(), ++count;
    const double bottom = sum / double(count);
    std::printf("[%s] bottom layer at %.4f m (%zu particles), lowest %.4f m\n", model.c_str(),
                bottom, count, lowest);
    EXPECT_GT(lowest, 0.5f * 0.01f) << model;
    EXPECT_NEAR(bottom, 2.25 * 0.01, 0.01) << model;
    if (model == "distance") {
      EXPECT_TRUE(solver.boundaryPositions().empty());
      EXPECT_GT(solver.wallOffsets().back(), 0u);
    }
  }
}

}  // namespace
}  // namespace il::sph
