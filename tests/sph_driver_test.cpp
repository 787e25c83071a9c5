// The fluid driver: tracked subset, respawn, stirrer, and a tiny pour scene end to end.
#include "il/drivers/sph_driver.h"

#include <gtest/gtest.h>

#include <limits>
#include <map>
#include <set>

#include <nlohmann/json.hpp>

#include "il/core/atomic_file.h"
#include "il/core/error.h"
#include "il/scenes/runner.h"
#include "il/scenes/scene.h"
#include "vtk_test_util.h"

namespace il::drivers {
namespace {

SphDriverSettings jetWithSink() {
  SphDriverSettings s;
  s.solver.particle_radius = 0.01;
  sph::NozzleEmitterSettings n;
  n.centre = Vec3d(0, 0, 0.3);
  n.radius_metres = 0.03;
  n.speed_metres_per_second = 1.0;
  s.emitters.push_back(n);
  s.kill_box = sph::RegionBox{Vec3d(-1, -1, 0.0), Vec3d(1, 1, 1)};
  s.tracked_particle_count = 40;
  return s;
}

TEST(SphDriver, RespawnedParticlesGetNewIdsAndTrajectoriesNeverJump) {
  SphDriver driver(jetWithSink(), {});
  std::map<ParticleId, std::pair<Vec3f, Vec3f>> last;  // id -> (position, velocity)
  std::set<ParticleId> dead;
  const double dt = 0.025;
  std::size_t respawned = 0;
  for (int k = 0; k < 40; ++k) {
    driver.advance(dt);
    const ParticleView v = driver.particles();
    ASSERT_TRUE(v.consistent());
    EXPECT_LE(v.size(), 40u);
    std::map<ParticleId, std::pair<Vec3f, Vec3f>> now;
    for (std::size_t i = 0; i < v.size(); ++i) {
      EXPECT_FALSE(dead.contains(v.ids[i])) << "id " << v.ids[i] << " came back";
      EXPECT_TRUE(now.emplace(v.ids[i], std::make_pair(v.positions[i], v.velocities[i])).second);
      const auto it = last.find(v.ids[i]);
      if (it == last.end()) continue;
      const float speed = std::max(it->second.second.norm(), v.velocities[i].norm());
      EXPECT_LE((v.positions[i] - it->second.first).norm(), 1.5f * speed * float(dt) + 0.005f);
    }
    for (const auto& [id, state] : last) {
      if (!now.contains(id)) dead.insert(id);
    }
    for (const auto& [id, state] : now) respawned += last.contains(id) || k == 0 ? 0 : 1;
    last = std::move(now);
  }
  EXPECT_GT(driver.flow().deleted().killBox, 0u);
  EXPECT_GT(dead.size(), 10u);
  EXPECT_GT(respawned, 10u);
  EXPECT_EQ(driver.particles().size(), 40u);
  EXPECT_EQ(driver.solver().particleCount(), driver.flow().expectedLiveCount());
}

TEST(SphDriver, TrackingAllParticlesIsZeroCopy) {
  SphDriverSettings s = jetWithSink();
  s.tracked_particle_count = 0;
  s.duration_seconds = 0.05;
  SphDriver driver(s, {});
  driver.advance(0.025);
  EXPECT_EQ(driver.particles().positions.data(), driver.solver().positions().data());
  EXPECT_FALSE(driver.finished());
  driver.advance(0.025);
  EXPECT_TRUE(driver.finished());
}

TEST(SphDriver, StirrerBoundaryFollowsItsKeyframes) {
  SphDriverSettings s;
  s.solver.particle_radius = 0.01;
  s.fluid_blocks.push_back({Vec3d(-0.1, -0.1, 0.0), Vec3d(0.1, 0.1, 0.06), Vec3d::Zero()});
  RigidKeyframe a, b;
  b.time_seconds = 1.0;
  b.rotation = Quatf(Eigen::AngleAxisf(0.5f * 3.14159265f, Vec3f::UnitZ()));
  s.stirrer_keyframes = {a, b};
  s.tracked_particle_count = 100;
  std::vector<SphBoundaryMesh> tank{
      {"tank", sph::makeBoxMesh(Aabb(Vec3f(-0.12f, -0.12f, -0.01f), Vec3f(0.12f, 0.12f, 0.2f))),
       true}};
  const TriangleMesh paddle =
      sph::makeBoxMesh(Aabb(Vec3f(0.04f, -0.01f, 0.02f), Vec3f(0.08f, 0.01f, 0.15f)));
  SphDriver driver(s, tank, paddle);
  // The paddle's volume holds no fluid, the tank's (a container) does.
  for (const Vec3f& x : driver.solver().positions()) {
    EXPECT_FALSE(x.x() > 0.035f && x.x() < 0.085f && std::abs(x.y()) < 0.015f && x.z() > 0.015f);
  }
  // 10 x 10 x 3 lattice sites; fluid keeps the boundary rest distance 2.25 r from every
  // boundary, so the layer at z = 0.01 (2 r above the floor at -0.01) goes, and in each of
  // the two others the 4 x 4 sites within 2.25 r of the paddle: 200 - 32.
  EXPECT_EQ(driver.solver().particleCount(), 168u);
  for (int k = 0; k < 20; ++k) driver.advance(0.025);
  const auto& stirrer = driver.solver().boundary(driver.stirrerBoundaryIndex());
  const Vec3f moved = stirrer.worldFromObject() * Vec3f(0.06f, 0, 0.1f);
  const float angle = std::atan2(moved.y(), moved.x());
  EXPECT_NEAR(angle, 0.25f * 3.14159265f, 0.01f);  // 45 degrees at t = 0.5 s
  EXPECT_NEAR(stirrer.angularVelocity().z(), 0.5f * 3.14159265f, 1e-4f);
}

TEST(SphDriver, WindTunnelNeedsZeroGravity) {
  SphDriverSettings s;
  s.wind_tunnel = sph::WindTunnelSettings{};
  s.wind_tunnel->max = Vec3d(1, 1, 1);
  try {
    s.validate("/drivers/0");
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("/drivers/0/solver/gravity"), std::string::npos);
  }
}

// A solid that sticks out of the tunnel, or into its inlet buffer, is refused before any
// fluid is made; one inside is fine.
TEST(SphDriver, SolidsMustBeInsideTheTunnelAndClearOfItsInlet) {
  SphDriverSettings s;
  s.solver.particle_radius = 0.05;
  s.solver.gravity = Vec3d::Zero();
  s.wind_tunnel = sph::WindTunnelSettings{};
  s.wind_tunnel->min = Vec3d(0, 0, 0);
  s.wind_tunnel->max = Vec3d(2, 1, 1);  // buffer: x < 4 layers x 2r = 0.4 m
  auto solid = [](const Vec3f& lo, const Vec3f& hi) {
    return std::vector<SphBoundaryMesh>{{"object", sph::makeBoxMesh(Aabb(lo, hi)), false}};
  };
  auto message = [&](const std::vector<SphBoundaryMesh>& b) -> std::string {
    try {
      SphDriver driver(s, b);
    } catch (const ConfigError& e) {
      return e.what();
    }
    return "";
  };
  EXPECT_NE(message(solid(Vec3f(0.8f, 0.3f, 0.3f), Vec3f(1.2f, 1.4f, 0.7f))).find("sticks out"),
            std::string::npos);
  EXPECT_NE(message(solid(Vec3f(0.2f, 0.3f, 0.3f), Vec3f(0.6f, 0.7f, 0.7f))).find("inlet buffer"),
            std::string::npos);
  // Resting on the floor (within r of the wall plane) and clear of the buffer: accepted.
  EXPECT_EQ(message(solid(Vec3f(0.8f, 0.3f, -0.02f), Vec3f(1.2f, 0.7f, 0.4f))), "");
}

const std::filesystem::path kDir = std::filesystem::path(IL_TEST_OUTPUT_DIR) / "sph_driver";

TEST(SphDriver, TrackedCountFarAboveTheFluidAllocatesNothingForIt) {
  SphDriverSettings s = jetWithSink();
  s.tracked_particle_count = std::numeric_limits<std::size_t>::max() / 2;  // past max_size()
  SphDriver driver(s, {});
  for (int k = 0; k < 8; ++k) driver.advance(0.025);
  EXPECT_GT(driver.particles().size(), 0u);
  EXPECT_EQ(driver.particles().size(), driver.solver().particleCount());
}

/// A 10 cm block of r = 1 cm fluid whose frames go to a fresh kDir / `folder` at `fps`.
SphDriverSettings blockWithFrames(const std::string& folder, double fps) {
  SphDriverSettings s;
  s.solver.particle_radius = 0.01;
  s.fluid_blocks.push_back({Vec3d(-0.05, -0.05, 0.0), Vec3d(0.05, 0.05, 0.05), Vec3d::Zero()});
  s.frames_directory = kDir / folder;
  s.frames_per_second = fps;
  std::filesystem::remove_all(s.frames_directory);
  return s;
}

TEST(SphDriver, BoundaryFrameZeroHoldsTheBoundaryParticles) {
  const SphDriverSettings s = blockWithFrames("frame_zero", 10);
  std::vector<SphBoundaryMesh> tank{
      {"tank", sph::makeBoxMesh(Aabb(Vec3f(-0.1f, -0.1f, -0.02f), Vec3f(0.1f, 0.1f, 0.1f))), true}};
  const SphDriver driver(s, tank);
  const std::size_t expected = driver.solver().boundary(0).size();
  ASSERT_GT(expected, 0u);
  EXPECT_EQ(driver.solver().boundaryPositions().size(), expected);  // before any step
  const std::string vtk = readFile(s.frames_directory / "boundary_000000.vtk");
  EXPECT_NE(vtk.find("POINTS " + std::to_string(expected) + " float"), std::string::npos);
}

/// Mean z velocity in a fluid frame (its "velocity" point array).
double meanFrameVelocityZ(const std::filesystem::path& path) {
  const std::vector<Vec3f> v = il::testing::vtkVectors(path, "velocity 3 ");
  EXPECT_FALSE(v.empty()) << path;
  double sum = 0;
  for (const Vec3f& x : v) sum += x.z();
  return v.empty() ? 0 : sum / double(v.size());
}

TEST(SphDriver, FluidFrameAtTimeTHoldsTheStateAtT) {
  // A block in free fall (no walls, no pressure): its velocity is -g t. Frames at 20 fps,
  // capture steps of 25 ms: frame k is written after 2k steps and must hold t = k / 20.
  const SphDriverSettings s = blockWithFrames("free_fall", 20);
  SphDriver driver(s, {});
  for (int step = 0; step < 8; ++step) driver.advance(0.025);
  for (int k = 0; k <= 4; ++k) {
    const double t = k / 20.0;
    const double vz =
        meanFrameVelocityZ(s.frames_directory / ("fluid_00000" + std::to_string(k) + ".vtk"));
    EXPECT_NEAR(vz, -9.81 * t, 0.01 * 9.81 * t + 1e-6) << "frame " << k << " (t = " << t << " s)";
  }
  // The ParaView index gives each frame its time; the boundary series has frame 0 alone.
  const auto fluid = nlohmann::json::parse(readFile(s.frames_directory / "fluid.vtk.series"));
  ASSERT_EQ(fluid["files"].size(), 5u);
  for (std::size_t k = 0; k <= 4; ++k) {
    EXPECT_EQ(fluid["files"][k]["name"], "fluid_00000" + std::to_string(k) + ".vtk");
    EXPECT_NEAR(fluid["files"][k]["time"].get<double>(), double(k) / 20.0, 1e-12);
  }
  const auto walls = nlohmann::json::parse(readFile(s.frames_directory / "boundary.vtk.series"));
  ASSERT_EQ(walls["files"].size(), 1u);
  EXPECT_EQ(walls["files"][0]["time"].get<double>(), 0.0);
}

TEST(SphDriver, FluidSourcesOutOfTheKillBoxReachAreErrors) {
  auto expectError = [](const SphDriverSettings& s, const std::string& needle) {
    try {
      s.validate("/drivers/0");
      FAIL() << "expected an error naming " << needle;
    } catch (const ConfigError& e) {
      EXPECT_NE(std::string(e.what()).find(needle + " lies outside kill_box"), std::string::npos)
          << e.what();
    }
  };
  SphDriverSettings nozzle = jetWithSink();  // kill box [-1, 1]^2 x [0, 1], r = 0.01
  std::get<sph::NozzleEmitterSettings>(nozzle.emitters[0]).centre = Vec3d(2, 0, 0.3);
  expectError(nozzle, "/drivers/0/emitters/0");
  // Just outside, within the radius + 4 r a particle can cover before the sinks see it.
  std::get<sph::NozzleEmitterSettings>(nozzle.emitters[0]).centre = Vec3d(1.06, 0, 0.3);
  EXPECT_NO_THROW(nozzle.validate("/drivers/0"));

  SphDriverSettings box = jetWithSink();
  sph::BoxEmitterSettings e;
  e.min = Vec3d(0, 0, -0.5);
  e.max = Vec3d(0.1, 0.1, -0.1);
  box.emitters.push_back(e);
  expectError(box, "/drivers/0/emitters/1");

  SphDriverSettings block = jetWithSink();
  block.fluid_blocks.push_back({Vec3d(0, 0, -0.2), Vec3d(0.1, 0.1, 0.0), Vec3d::Zero()});
  expectError(block, "/drivers/0/fluid_blocks/0");  // touching the kill box is not enough
  block.fluid_blocks[0].max.z() = 0.05;
  EXPECT_NO_THROW(block.validate("/drivers/0"));
}

TEST(SphScene, TinyPourThroughTheRunnerGivesASignatureAndFrames) {
  const std::string text = R"({
    "object": { "mesh": "builtin:box", "transform": { "scale": 0.4 } },
    "interaction_space": { "margin": 0.1 },
    "drivers": [ { "type": "sph",
      "solver": { "particle_radius": 0.01, "cfl_factor": 0.5 },
      "emitters": [ { "type": "nozzle", "centre": [0, 0, 0.35], "radius_metres": 0.03,
                      "speed_metres_per_second": 1.0, "stop_seconds": 0.3 } ],
      "kill_box": { "min": [-0.5, -0.5, -0.1], "max": [0.5, 0.5, 0.5] },
      "tracked_particle_count": 200 } ],
    "capture": { "dt_seconds": 0.025, "duration_seconds": 0.5 },
    "landscape": { "sensors": { "sample_distance": 0.02 } },
    "output": { "particles_vtk_fps": 10, "fields_vdb": false, "sensor_index_vdb": false }
  })";
  writeTextAtomically(kDir / "tiny_pour.json", text);
  const scenes::Scene scene = scenes::loadScene(kDir / "tiny_pour.json");
  scenes::RunOptions options;
  options.output_dir = kDir / "tiny_pour";
  const scenes::RunResult r = scenes::runScene(scene, options);
  EXPECT_GT(r.samples, 100u);
  EXPECT_GT(r.signature.full().active_sensors, 0u);
  EXPECT_TRUE(std::filesystem::exists(options.output_dir / "particles_0" / "fluid_000004.vtk"));
  EXPECT_TRUE(std::filesystem::exists(options.output_dir / "particles_0" / "boundary_000000.vtk"));
}

}  // namespace
}  // namespace il::drivers
