// Validation against an experiment in 3D: SPHERIC benchmark test 2, the dam break with an
// obstacle of Kleefsman et al. (2005), whose water heights MARIN measured at probes along
// the tank (tests/data/spheric_test2_heights.csv). The geometry is the benchmark's: a
// 3.22 x 1 x 1 m tank, a 1.228 m long, 0.55 m high column at its far end, a 0.161 x
// 0.403 x 0.161 m box on the floor in the flow's way. At r = 2 cm (10,500 particles, a
// few seconds, default solver settings) the solver must reproduce the first 0.8 s: the
// reservoir draining (H4), the front reaching H3 and H2 at the measured times, and the
// heights behind it.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "il/sph/boundary.h"
#include "il/sph/fluid_fill.h"
#include "il/sph/solver.h"

namespace il::sph {
namespace {

struct Probe {
  const char* name;
  float x;
};
constexpr Probe kProbes[] = {{"H2", 0.992f}, {"H3", 1.488f}, {"H4", 2.638f}};

struct Row {
  double t;
  double h[3];  // H2, H3, H4
};

std::vector<Row> measurements() {
  std::ifstream in(std::filesystem::path(IL_SOURCE_DIR) / "tests/data/spheric_test2_heights.csv");
  EXPECT_TRUE(in) << "tests/data/spheric_test2_heights.csv";
  std::vector<Row> rows;
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#' || line[0] == 't') continue;
    std::replace(line.begin(), line.end(), ',', ' ');
    std::istringstream fields(line);
    Row r{};
    fields >> r.t >> r.h[0] >> r.h[1] >> r.h[2];
    rows.push_back(r);
  }
  return rows;
}

// The free-surface elevation at a probe, as the experiment's probes measure it: the top
// (centre + r) of the column of fluid standing on the floor within `radius` of the
// probe's vertical line, climbing from the floor while the next particle is at most a
// lattice spacing and a half higher. Spray above a gap (a sheet thrown off the obstacle
// passes over H2) does not count, as it does not wet a probe's full length.
double elevationAt(const Solver& solver, float x, float radius) {
  const double r = solver.settings().particle_radius;
  std::vector<double> z;
  for (const Vec3f& p : solver.positions())
    if ((p.x() - x) * (p.x() - x) + p.y() * p.y() < radius * radius) z.push_back(p.z());
  std::sort(z.begin(), z.end());
  double top = 0;
  for (const double zi : z) {
    if (zi - r - top > 3 * r) break;  // a gap of more than 1.5 spacings
    top = zi + r;
  }
  return top;
}

// First time a probe's depth exceeds 2 cm, linearly between samples; -1 if never.
double arrival(const std::vector<Row>& rows, const std::vector<std::array<double, 3>>& h, int k) {
  for (std::size_t i = 1; i < rows.size(); ++i)
    if (h[i][k] > 0.02) {
      const double a = h[i - 1][k], b = h[i][k];
      return rows[i - 1].t + (rows[i].t - rows[i - 1].t) * (0.02 - a) / (b - a);
    }
  return -1;
}

TEST(SphericTest2, ProbeHeightsFollowTheMeasurements) {
  const std::vector<Row> rows = measurements();
  ASSERT_EQ(rows.size(), 17u);
  SolverSettings s;
  s.particle_radius = 0.02;
  Solver solver(s);
  solver.addBoundary(makeBoxMesh(Aabb(Vec3f(0, -0.5f, 0), Vec3f(3.22f, 0.5f, 1))), "tank");
  solver.addBoundary(
      makeBoxMesh(Aabb(Vec3f(0.6635f, -0.2015f, 0), Vec3f(0.8245f, 0.2015f, 0.161f))), "obstacle");
  // The column's lattice is laid from 1.25 r inside the walls, so that its outer layers sit
  // at the walls' rest distance of 2.25 r (from the tank's corner the first sites would
  // be r away and dropped, leaving the column a layer short at the floor and each wall).
  const float inset = 1.25f * float(s.particle_radius);
  solver.addFluidBlock(
      Aabb(Vec3f(3.22f - 1.228f, -0.5f + inset, inset), Vec3f(3.22f - inset, 0.5f - inset, 0.55f)),
      Vec3f::Zero());
  const float radius = 0.06f;
  std::vector<std::array<double, 3>> sim;
  for (const Row& row : rows) {
    if (row.t > 0) solver.advance(row.t - solver.timeSeconds());
    std::array<double, 3> h{};
    for (int k = 0; k < 3; ++k) h[k] = elevationAt(solver, kProbes[k].x, radius);
    sim.push_back(h);
  }
  EXPECT_NEAR(sim[0][2], 0.55, 0.01) << "the reservoir probe starts at the column's top";
  double meanError[3] = {0, 0, 0};
  for (std::size_t i = 0; i < rows.size(); ++i) {
    std::printf("t %.2f", rows[i].t);
    for (int k = 0; k < 3; ++k) {
      std::printf("  %s %.3f (%.3f)", kProbes[k].name, sim[i][k], rows[i].h[k]);
      meanError[k] += std::abs(sim[i][k] - rows[i].h[k]) / double(rows.size());
    }
    std::printf("\n");
  }
  const double arrivalH3 = arrival(rows, sim, 1), arrivalH2 = arrival(rows, sim, 0);
  std::printf(
      "mean |error|: H2 %.4f, H3 %.4f, H4 %.4f m; front at H3 %.3f s (measured 0.19), "
      "at H2 %.3f s (measured 0.37)\n",
      meanError[0], meanError[1], meanError[2], arrivalH3, arrivalH2);
  // Measured (session 6): the front reaches H3 at 0.222 s and H2 at 0.367 s; mean errors
  // H2 0.011, H3 0.034, H4 0.008 m. H3 stands 4-6 cm above the measurement from 0.3 s on
  // (the front's tongue is two particles thick at this resolution and rolls over); H4,
  // the reservoir, drains within a centimetre of the experiment.
  EXPECT_NEAR(arrivalH3, 0.19, 0.05);
  EXPECT_NEAR(arrivalH2, 0.37, 0.05);
  EXPECT_LT(meanError[0], 0.025) << "H2";
  EXPECT_LT(meanError[1], 0.05) << "H3";
  EXPECT_LT(meanError[2], 0.015) << "H4";
}

}  // namespace
}  // namespace il::sph
