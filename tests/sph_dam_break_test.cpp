// Validation: the surge front of a collapsing water column against Martin & Moyce (1952),
// "An experimental study of the collapse of liquid columns on a rigid horizontal plane",
// Phil. Trans. R. Soc. A 244, n^2 = 2 (column height 2a on a base of width a).
//
// Quasi-2D: a slab three particle layers thick between two walls (no wall friction in the
// Akinci coupling, so the side walls do not slow the flow). Dimensionless time
// T = t sqrt(2 g / a), front Z = x / a, x measured from the back wall.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include "il/sph/solver.h"

namespace il::sph {
namespace {

struct FrontSample {
  double T = 0, Z = 0;
};

std::vector<FrontSample> runDamBreak(double radius, double a, double endT) {
  SolverSettings s;
  s.particle_radius = radius;
  Solver solver(s);
  const double g = 9.81;
  const float r = float(radius), fa = float(a);
  const float width = 10.f * r;  // lattice sites at 3r, 5r, 7r stay (2.25 r wall clearance)
  solver.addBoundary(makeBoxMesh(Aabb(Vec3f(0, 0, 0), Vec3f(8.f * fa, width, 3.f * fa))), "tank");
  const std::size_t n =
      solver.addFluidBlock(Aabb(Vec3f(0, 0, 0), Vec3f(fa, width, 2.f * fa)), Vec3f::Zero());
  EXPECT_GT(n, 1000u);
  const double timeScale = std::sqrt(2.0 * g / a);
  std::vector<FrontSample> front;
  std::vector<float> xs;
  const auto record = [&](const Solver& sv) {
    // The leading edge: the third particle from the front (one per slab layer), plus r
    // for the cube it stands for, so that a lone particle ahead does not count as the front.
    xs.assign(sv.particleCount(), 0.f);
    for (std::size_t i = 0; i < xs.size(); ++i) xs[i] = sv.positions()[i].x();
    std::nth_element(xs.begin(), xs.begin() + 2, xs.end(), std::greater<>());
    front.push_back({sv.timeSeconds() * timeScale, (double(xs[2]) + radius) / a});
  };
  record(solver);
  solver.addStepCallback(record);
  solver.advance(endT / timeScale);
  return front;
}

double frontAt(const std::vector<FrontSample>& f, double T) {
  for (std::size_t i = 1; i < f.size(); ++i)
    if (f[i].T >= T) {
      const double w = (T - f[i - 1].T) / (f[i].T - f[i - 1].T);
      return f[i - 1].Z + w * (f[i].Z - f[i - 1].Z);
    }
  return f.back().Z;
}

TEST(DamBreak, FrontFollowsMartinMoyce) {
  const double a = 0.1;
  const std::vector<FrontSample> front = runDamBreak(0.002, a, 5.2);
  ASSERT_GT(front.size(), 10u);
  EXPECT_NEAR(front.front().Z, 1.0, 0.03);  // the column starts a wide
  const FrontSample reference[] = {{0.83, 1.22}, {2.00, 2.29}, {3.35, 4.13}, {5.09, 6.98}};
  for (const FrontSample& ref : reference) {
    const double z = frontAt(front, ref.T);
    std::printf("T = %.2f: Z = %.3f (Martin & Moyce %.2f, error %+.1f %%)\n", ref.T, z, ref.Z,
                100.0 * (z - ref.Z) / ref.Z);
    EXPECT_NEAR(z, ref.Z, 0.10 * ref.Z) << "T = " << ref.T;
  }
}

}  // namespace
}  // namespace il::sph
