#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <utility>

#include "il/core/error.h"
#include "il/sph/particle_vtk.h"
#include "il/sph/pressure_solver_wcsph.h"
#include "il/sph/solver.h"
#include "sph_test_util.h"

namespace il::sph {
namespace {

SolverSettings smallSettings() {
  SolverSettings s;
  s.particle_radius = 0.01;
  return s;
}

// validate("/sph") must refuse `s` with an error that names `pointer`.
void expectRefusedNaming(const SolverSettings& s, const std::string& pointer) {
  try {
    s.validate("/sph");
    ADD_FAILURE() << "accepted; expected an error naming " << pointer;
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find(pointer), std::string::npos) << e.what();
  }
}

TEST(SolverSettings, ValidateNamesTheJsonPath) {
  SolverSettings s;
  EXPECT_NO_THROW(s.validate("/sph"));
  s.viscosity = -1;
  expectRefusedNaming(s, "/sph/viscosity");
  s = SolverSettings{};
  s.pressure_solver = "pcisph";
  EXPECT_THROW(s.validate("/sph"), ConfigError);
  s = SolverSettings{};
  s.kernel = "poly6";
  EXPECT_THROW(s.validate(), ConfigError);
  s = SolverSettings{};
  s.particle_radius = 1e-300;  // positive, but zero as a float
  expectRefusedNaming(s, "/sph/particle_radius");
  s = SolverSettings{};
  s.boundary_model = "sdf";
  expectRefusedNaming(s, "/sph/boundary_model");
  // The distance model packs its solid for the rest distance, which it must reach.
  s = SolverSettings{};
  s.boundary_model = "distance";
  s.boundary_rest_distance_factor = 3.5;  // fine for particles, beyond 0.75 h / r here
  expectRefusedNaming(s, "/sph/boundary_rest_distance_factor");
  s.boundary_model = "particles";
  EXPECT_NO_THROW(s.validate("/sph"));
  s = SolverSettings{};
  s.max_iterations = 1;  // below min_iterations: reported, not clamped
  EXPECT_THROW(s.validate(), ConfigError);
  EXPECT_THROW(Solver{s}, ConfigError);
}

TEST(PressureSolverRegistry, CreatesByNameAndAcceptsUserMethods) {
  PressureSolverRegistry r = PressureSolverRegistry::withBuiltins();
  EXPECT_EQ(r.create("dfsph", SolverSettings{})->name(), "dfsph");
  EXPECT_EQ(r.create("wcsph", SolverSettings{})->name(), "wcsph");
  EXPECT_THROW(r.create("iisph", SolverSettings{}), ConfigError);
  r.add("wcsph2", [](const SolverSettings& s) { return std::make_unique<PressureSolverWCSPH>(s); });
  SolverSettings s = smallSettings();
  s.pressure_solver = "wcsph2";
  EXPECT_NO_THROW(Solver(s, r));
}

TEST(Solver, NanStopsWithTimeStepAndParticle) {
  Solver solver(smallSettings());
  solver.addBoundary(makeBoxMesh(Aabb(Vec3f(0, 0, 0), Vec3f(0.2f, 0.2f, 0.3f))), "tank");
  solver.addFluidBlock(Aabb(Vec3f(0, 0, 0), Vec3f(0.1f, 0.1f, 0.1f)), Vec3f::Zero());
  for (int i = 0; i < 3; ++i) solver.step();
  const std::size_t victim = 17;
  const ParticleId id = solver.ids()[victim];
  solver.mutableVelocities()[victim].x() = std::numeric_limits<float>::quiet_NaN();
  try {
    solver.step();
    FAIL() << "no RuntimeFailure";
  } catch (const RuntimeFailure& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("step 3"), std::string::npos) << m;
    EXPECT_NE(m.find("t = "), std::string::npos) << m;
    EXPECT_NE(m.find("particle id " + std::to_string(id)), std::string::npos) << m;
  }
}

TEST(Solver, CflBelowMinimumStops) {
  Solver solver(smallSettings());
  solver.addFluidBlock(Aabb(Vec3f(0, 0, 0), Vec3f(0.06f, 0.06f, 0.06f)), Vec3f::Zero());
  solver.mutableVelocities()[5] = Vec3f(0, 0, 1e6f);
  const ParticleId id = solver.ids()[5];  // the step sorts first: remember the id
  try {
    solver.step();
    FAIL() << "no RuntimeFailure";
  } catch (const RuntimeFailure& e) {
    EXPECT_NE(std::string(e.what()).find("min_time_step_seconds"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("particle id " + std::to_string(id)), std::string::npos)
        << e.what();
  }
}

TEST(Solver, AdvanceEndsExactlyAndCallsBack) {
  Solver solver(smallSettings());
  solver.addBoundary(makeBoxMesh(Aabb(Vec3f(0, 0, 0), Vec3f(0.2f, 0.2f, 0.3f))), "tank");
  solver.addFluidBlock(Aabb(Vec3f(0, 0, 0), Vec3f(0.1f, 0.1f, 0.1f)), Vec3f::Zero());
  int calls = 0;
  solver.addStepCallback([&](const Solver&) { ++calls; });
  const std::size_t steps = solver.advance(0.0123);
  EXPECT_EQ(solver.timeSeconds(), 0.0123);
  EXPECT_EQ(std::size_t(calls), steps);
  EXPECT_GE(steps, 3u);  // 5 ms max step: at least 3
  solver.advance(0.0377);
  EXPECT_DOUBLE_EQ(solver.timeSeconds(), 0.05);
}

// A step cut short to land on an advance() target (a sliver at a frame end) must not
// throttle the next steps through the growth limit: before the fix, a 1e-8 s sliver allowed
// at most 2e-8 s next, below min_time_step_seconds, and the run stopped.
TEST(Solver, SliverStepAtAFrameEndDoesNotThrottleTheNextFrame) {
  Solver solver(smallSettings());
  solver.addBoundary(makeBoxMesh(Aabb(Vec3f(0, 0, 0), Vec3f(0.2f, 0.2f, 0.3f))), "tank");
  solver.addFluidBlock(Aabb(Vec3f(0, 0, 0), Vec3f(0.1f, 0.1f, 0.1f)), Vec3f::Zero());
  solver.advance(0.01);
  EXPECT_EQ(solver.advance(1e-8), 1u);
  ASSERT_NO_THROW(solver.advance(0.01));
  EXPECT_GT(solver.lastStats().timeStepSeconds, 1e-4);
}

// A remainder just over one CFL step is split in half instead of leaving a sliver step,
// whose density solve would have to remove the whole density error within it (pour scenes
// blew up to hundreds of m/s that way).
TEST(Solver, RemainderJustOverOneStepIsSplitNotLeftAsASliver) {
  SolverSettings s = smallSettings();
  s.max_time_step_seconds = 1e-3;  // the binding bound for fluid at rest
  Solver solver(s);
  solver.addBoundary(makeBoxMesh(Aabb(Vec3f(0, 0, 0), Vec3f(0.2f, 0.2f, 0.3f))), "tank");
  solver.addFluidBlock(Aabb(Vec3f(0, 0, 0), Vec3f(0.1f, 0.1f, 0.1f)), Vec3f::Zero());
  solver.advance(0.01);
  solver.advance(3e-4);  // a cut step: the next nominal step estimate is small
  std::vector<double> steps;
  solver.addStepCallback(
      [&](const Solver& sv) { steps.push_back(sv.lastStats().timeStepSeconds); });
  solver.advance(1.01e-3);
  ASSERT_FALSE(steps.empty());
  for (double dt : steps) EXPECT_GT(dt, 0.4e-3) << "a sliver step of " << dt << " s";
}

TEST(SolverSettings, ParticleVolumeFactorScalesTheMassPerParticle) {
  SolverSettings s = smallSettings();
  const float mass = Solver(s).particleMassKg();
  s.particle_volume_factor = 0.8;  // SPlisHSPlasH's 0.8 (2r)^3
  EXPECT_NEAR(Solver(s).particleMassKg(), 0.8f * mass, 1e-6f * mass);
  EXPECT_NEAR(mass, 1000 * std::pow(0.02, 3), 1e-4 * mass) << "cubic spline: V0 = (2r)^3";
  for (const double bad : {0.3, 1.2, std::nan("")}) {
    s.particle_volume_factor = bad;
    EXPECT_THROW(s.validate("/sph"), ConfigError) << bad;
  }
}

// NoPressure isolates the leak guard from the pressure coupling (Akinci walls alone
// already stop a single particle at these speeds).
double lowestHeight(bool correction, const std::string& method,
                    const std::string& model = "particles") {
  SolverSettings s = smallSettings();
  s.boundary_model = model;
  s.gravity = Vec3d::Zero();
  s.boundary_correction = correction;
  s.pressure_solver = method;
  Solver solver(s, test_util::registryWithNoPressure());
  TriangleMesh plane;
  plane.vertices = {Vec3f(-1, -1, 0), Vec3f(1, -1, 0), Vec3f(-1, 1, 0), Vec3f(1, 1, 0)};
  plane.triangles = {{0, 1, 2}, {1, 3, 2}};
  solver.addBoundary(plane, "floor");
  solver.addParticle(Vec3f(0.003f, 0.001f, 0.05f), Vec3f(0, 0, -20));
  double lowest = 1;
  for (int i = 0; i < 40; ++i) {
    solver.step();
    lowest = std::min(lowest, double(solver.positions()[0].z()));
  }
  return lowest;
}

TEST(Solver, LeakGuardKeepsFastParticleOutOfTheWall) {
  EXPECT_LT(lowestHeight(false, "none"), 0.0) << "the test would not detect a leak";
  EXPECT_GE(lowestHeight(true, "none"), 0.5 * 0.01 * 0.999);
  for (const std::string method : {"dfsph", "wcsph"})
    EXPECT_GE(lowestHeight(true, method), 0.5 * 0.01 * 0.999) << method;
  // Akinci walls alone stop it under DFSPH. Under WCSPH (B = 50 kPa, c = 18.7 m/s) the
  // particle at ~Mach 1 reaches the wall plane, where the boundary density gradient
  // vanishes, and passes: the case the guard exists for.
  EXPECT_GT(lowestHeight(false, "dfsph"), 0.0);
  // The same with the distance boundary model.
  EXPECT_LT(lowestHeight(false, "none", "distance"), 0.0);
  for (const std::string method : {"none", "dfsph", "wcsph"})
    EXPECT_GE(lowestHeight(true, method, "distance"), 0.5 * 0.01 * 0.999) << method;
}

// A pressure solver that kicks every particle down by `drop` metres over the step: a
// particle that had no boundary neighbours at the step's start moves through the wall.
class DownwardKick final : public PressureSolver {
 public:
  explicit DownwardKick(float drop) : drop_(drop) {}
  std::string name() const override { return "kick"; }
  void beginStep(StepContext&, double) override {}
  double maxTimeStepSeconds(const StepContext&) const override { return 1e30; }
  void solve(StepContext& c, double dt) override {
    for (Vec3f& v : c.velocities) v = Vec3f(0, 0, -drop_ / float(dt));
  }
  void remap(std::span<const std::uint32_t>) override {}
  std::size_t memoryBytes() const override { return 0; }

 private:
  float drop_;
};

// Height after one step of a particle `start` above a floor kicked down by `drop`. At 5 r
// its nearest boundary sample is 5 r > h = 4 r away, so it has no boundary neighbours
// (and no wall of the distance model, which acts within h of the mesh).
double heightAfterKick(bool correction, float start, float drop,
                       const std::string& model = "particles") {
  SolverSettings s = smallSettings();
  s.boundary_model = model;
  s.gravity = Vec3d::Zero();
  s.boundary_correction = correction;
  s.pressure_solver = "kick";
  s.max_pressure_displacement_factor = 8;  // let the kick through the velocity cap
  PressureSolverRegistry registry = PressureSolverRegistry::withBuiltins();
  registry.add("kick",
               [drop](const SolverSettings&) { return std::make_unique<DownwardKick>(drop); });
  Solver solver(s, registry);
  TriangleMesh plane;
  plane.vertices = {Vec3f(-1, -1, 0), Vec3f(1, -1, 0), Vec3f(-1, 1, 0), Vec3f(1, 1, 0)};
  plane.triangles = {{0, 1, 2}, {1, 3, 2}};
  solver.addBoundary(plane, "floor");
  solver.addParticle(Vec3f(0.003f, 0.001f, start), Vec3f::Zero());
  solver.step();
  EXPECT_EQ(solver.wallOffsets().back(), 0u) << "the particle started near the wall";
  return solver.positions()[0].z();
}

TEST(Solver, LeakGuardCatchesParticlesThatStartedFarFromTheWall) {
  const float r = 0.01f;
  const float start = 5 * r;
  for (const std::string model : {"particles", "distance"}) {
    // 1 r below the floor (a path sampled once), 9 r below (several lookups along the
    // path).
    for (const float drop : {start + r, start + 9 * r}) {
      EXPECT_LT(heightAfterKick(false, start, drop, model), 0.0)
          << model << ": the test would not detect a leak";
      EXPECT_GE(heightAfterKick(true, start, drop, model), 0.5 * r * 0.999) << model << drop;
    }
    // A kick that stops short of the minimum distance is left alone.
    EXPECT_NEAR(heightAfterKick(true, start, 2 * r, model), start - 2 * r, 1e-6) << model;
  }
}

TEST(Solver, KinematicBoundaryMovesWithItsVelocity) {
  Solver solver(smallSettings());
  const std::size_t b =
      solver.addBoundary(makeBoxMesh(Aabb(Vec3f(0, 0, 0), Vec3f(0.05f, 0.05f, 0.05f))), "stirrer");
  solver.addFluidBlock(Aabb(Vec3f(0.2f, 0, 0), Vec3f(0.26f, 0.06f, 0.06f)), Vec3f::Zero());
  solver.setBoundaryTransform(b, Affine3f::Identity(), Vec3f(0.5f, 0, 0), Vec3f(0, 0, 1));
  solver.advance(0.1);
  const Affine3f& t = solver.boundary(b).worldFromObject();
  EXPECT_NEAR(t.translation().x(), 0.05f, 1e-5f);
  EXPECT_NEAR(Eigen::AngleAxisf(t.linear()).angle(), 0.1f, 1e-4f);
  const Vec3f first = t * solver.boundary(b).localPositions()[0];
  solver.step();  // boundary particles are placed at the pose the step started from
  EXPECT_TRUE(solver.boundaryPositions()[0].isApprox(first, 1e-5f));
  EXPECT_THROW(solver.setBoundaryTransform(7, Affine3f::Identity(), Vec3f::Zero(), Vec3f::Zero()),
               ConfigError);
}

TEST(Solver, SortingKeepsIdsAndWritesVtk) {
  SolverSettings s = smallSettings();
  s.sort_interval = 2;
  Solver solver(s);
  solver.addBoundary(makeBoxMesh(Aabb(Vec3f(0, 0, 0), Vec3f(0.2f, 0.2f, 0.3f))), "tank");
  const std::size_t n =
      solver.addFluidBlock(Aabb(Vec3f(0, 0, 0), Vec3f(0.1f, 0.1f, 0.1f)), Vec3f::Zero());
  for (int i = 0; i < 6; ++i) solver.step();
  std::vector<ParticleId> ids(solver.ids().begin(), solver.ids().end());
  std::sort(ids.begin(), ids.end());
  ASSERT_EQ(ids.size(), n);
  for (std::size_t i = 0; i < n; ++i) EXPECT_EQ(ids[i], i);
  std::vector<std::uint8_t> keep(n, 1);
  keep[0] = 0;
  const ParticleId gone = solver.ids()[0];
  solver.removeParticles(keep);
  EXPECT_EQ(solver.particleCount(), n - 1);
  for (ParticleId id : solver.ids()) EXPECT_NE(id, gone);
  solver.step();
  EXPECT_EQ(solver.addParticle(Vec3f(0.05f, 0.05f, 0.15f), Vec3f::Zero()), n);
  solver.step();
  const auto dir = std::filesystem::path(IL_TEST_OUTPUT_DIR) / "sph";
  std::filesystem::create_directories(dir);
  writeParticlesVtk(dir / "frame.vtk", solver);
  writeBoundaryVtk(dir / "boundary.vtk", solver);
  EXPECT_GT(std::filesystem::file_size(dir / "frame.vtk"), n * 12);
  EXPECT_GT(std::filesystem::file_size(dir / "boundary.vtk"), 100u);
}

// Without boundary particles the boundary frames hold the meshes, posed where they are.
TEST(Solver, DistanceModelBoundaryVtkHoldsThePosedMeshes) {
  SolverSettings s = smallSettings();
  s.boundary_model = "distance";
  Solver solver(s);
  solver.addBoundary(makeBoxMesh(Aabb(Vec3f(0, 0, 0), Vec3f(0.2f, 0.2f, 0.3f))), "tank");
  const TriangleMesh box = makeBoxMesh(Aabb(Vec3f(0, 0, 0), Vec3f(0.05f, 0.05f, 0.05f)));
  const std::size_t stirrer = solver.addBoundary(box, "stirrer");
  Affine3f pose = Affine3f::Identity();
  pose.translation() = Vec3f(0.1f, 0.1f, 0.1f);
  solver.setBoundaryTransform(stirrer, pose, Vec3f::Zero(), Vec3f::Zero());
  const auto path = std::filesystem::path(IL_TEST_OUTPUT_DIR) / "sph" / "distance_boundary.vtk";
  std::filesystem::create_directories(path.parent_path());
  writeBoundaryVtk(path, solver);
  std::ifstream in(path, std::ios::binary);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("POINTS 16 float\n"), std::string::npos);
  EXPECT_NE(text.find("POLYGONS 24 96\n"), std::string::npos);
  EXPECT_NE(text.find("boundary"), std::string::npos);
  // The stirrer's first vertex (big-endian floats after the tank's 8), moved by the pose.
  const std::size_t at = text.find("POINTS 16 float\n") + 16 + 8 * 12;
  float xyz[3];
  for (int k = 0; k < 3; ++k) {
    std::uint32_t bits = 0;
    for (int b = 0; b < 4; ++b) bits = (bits << 8) | std::uint8_t(text[at + 4 * k + b]);
    std::memcpy(&xyz[k], &bits, 4);
  }
  EXPECT_TRUE(Vec3f(xyz[0], xyz[1], xyz[2]).isApprox(pose * box.vertices[0], 1e-6f));
}

}  // namespace
}  // namespace il::sph
