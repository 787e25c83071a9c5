// End-to-end: a scene file through capture and encoding to files on disk.
#include "il/scenes/runner.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>

#include <tbb/global_control.h>
#include <nlohmann/json.hpp>

#include "il/core/atomic_file.h"
#include "il/core/error.h"
#include "il/drivers/trajectory_file.h"
#include "il/landscape/signature_io.h"
#include "vtk_test_util.h"

namespace il::scenes {
namespace {

const std::filesystem::path kDir = std::filesystem::path(IL_TEST_OUTPUT_DIR) / "runner";

/// The library's default scene, shortened so that the test stays quick.
Scene quickScene() {
  Scene s = loadScene(resolveScenePath("sweep_chair"));
  s.capture.duration_seconds = 2.0;
  s.drivers[0].particle_count = 500;
  return s;
}

TEST(Runner, WritesSignatureAndVisualFiles) {
  RunOptions options;
  options.output_dir = kDir / "full";
  const RunResult r = runScene(quickScene(), options);
  EXPECT_GT(r.samples, 1000u);
  EXPECT_GT(r.signature.full().active_sensors, 10u);
  EXPECT_EQ(r.signature.stats.frames, 81u);  // t = 0, 0.025, ..., 2.0
  EXPECT_GT(r.signature.stats.sensors, 1000u);
  for (const char* name :
       {"signature.sig.json", "signature.sig", "run.json", "object.vtk", "sensors.vtk",
        "trajectories.vtk", "fields.vtk", "fields.vdb", "sensor_index.vdb", "preview.png"}) {
    EXPECT_TRUE(std::filesystem::exists(options.output_dir / name)) << name;
  }
  const auto fromJson = landscape::readSignature(options.output_dir / "signature.sig.json");
  const auto fromBinary = landscape::readSignature(options.output_dir / "signature.sig");
  EXPECT_EQ(landscape::distance(fromJson, r.signature), 0.0);
  EXPECT_EQ(fromBinary.full().histograms, r.signature.full().histograms);
  EXPECT_EQ(fromJson.scene_hash, quickScene().hash);
}

using il::testing::vtkPoints;

TEST(Runner, MotionAndMeshFramesAreParaViewSeriesWithTheirTimes) {
  Scene scene = quickScene();
  scene.output.particles_vtk_fps = 4;
  RunOptions options;
  options.output_dir = kDir / "frames";
  runScene(scene, options);
  const auto dir = options.output_dir / "particles_0";
  for (const char* stem : {"motion", "mesh"}) {
    const auto index = nlohmann::json::parse(readFile(dir / (std::string(stem) + ".vtk.series")));
    EXPECT_EQ(index["file-series-version"], "1.0");
    ASSERT_EQ(index["files"].size(), 9u) << stem;  // t = 0, 0.25, ..., 2 s
    for (std::size_t k = 0; k < 9; ++k) {
      char name[32];
      std::snprintf(name, sizeof name, "%s_%06zu.vtk", stem, k);
      EXPECT_EQ(index["files"][k]["name"], name);
      EXPECT_NEAR(index["files"][k]["time"].get<double>(), 0.25 * double(k), 1e-12);
      EXPECT_TRUE(std::filesystem::exists(dir / name)) << name;
    }
  }
  EXPECT_EQ(vtkPoints(dir / "motion_000004.vtk").size(), 500u);
  // Frame 0 is the chair at its first keyframe: no rotation, translated by (3, 0, 2.2).
  const TriangleMesh chair = scene.drivers[0].shape.load();
  const std::vector<Vec3f> posed = vtkPoints(dir / "mesh_000000.vtk");
  ASSERT_EQ(posed.size(), chair.vertexCount());
  for (std::size_t v = 0; v < posed.size(); v += 97) {
    EXPECT_LT((posed[v] - chair.vertices[v] - Vec3f(3.f, 0.f, 2.2f)).norm(), 1e-5f) << v;
  }
  EXPECT_NE(vtkPoints(dir / "mesh_000008.vtk"), posed);  // it moved
}

TEST(Runner, FieldsVtkHoldsEveryActiveCellAtItsWorldBox) {
  RunOptions options;
  options.output_dir = kDir / "fields_vtk";
  options.keep_fields = true;
  const RunResult r = runScene(quickScene(), options);
  std::size_t cells = 0;
  for (const auto& f : r.fields) cells += f.cells.size();
  ASSERT_GT(cells, 1000u);
  const auto path = options.output_dir / "fields.vtk";
  const std::vector<Vec3f> corners = vtkPoints(path);
  ASSERT_EQ(corners.size(), 8 * cells);
  const std::string text = readFile(path);
  EXPECT_NE(text.find("CELL_DATA " + std::to_string(cells) + "\n"), std::string::npos);
  for (const char* field : {"velocity 3 ", "dilatation 1 ", "orientation 1 ", "samples 1 ",
                            "weight 1 ", "level 1 ", "sensor 1 "}) {
    EXPECT_NE(text.find(std::string("\n") + field + std::to_string(cells) + " float"),
              std::string::npos)
        << field;
  }
  // Voxel 0 is the first active cell of the first field: its min corner is the sensor's
  // corner plus the cell's offset (x fastest), its max corner one cell further.
  const auto& f = r.fields[0];
  const landscape::Sensor& sensor = r.sensor_field->sensors()[f.sensor];
  const int res = quickScene().encoder.field_resolution;
  const int c = f.cells[0];
  const Vec3f size = sensor.extent() / float(res);
  const Vec3f lo =
      sensor.box.min() +
      size.cwiseProduct(Vec3f(float(c % res), float((c / res) % res), float(c / (res * res))));
  EXPECT_LT((corners[0] - lo).norm(), 1e-5f);
  EXPECT_LT((corners[7] - (lo + size)).norm(), 1e-5f);
}

TEST(Runner, SameSeedGivesBitIdenticalSignatureFilesAtAnyThreadCount) {
  std::string files[2];
  for (int threads : {1, 2}) {
    tbb::global_control limit(tbb::global_control::max_allowed_parallelism, threads);
    RunOptions options;
    options.output_dir = kDir / ("threads" + std::to_string(threads));
    options.write_visuals = false;
    runScene(quickScene(), options);
    files[threads - 1] = readFile(options.output_dir / "signature.sig.json") +
                         readFile(options.output_dir / "signature.sig");
  }
  EXPECT_EQ(files[0], files[1]);
}

TEST(Runner, DifferentSeedsOrScenesGiveDifferentSignatures) {
  RunOptions options;
  const RunResult a = runScene(quickScene(), options);
  options.seed = 99;
  const RunResult b = runScene(quickScene(), options);
  EXPECT_EQ(b.signature.seed, 99u);
  EXPECT_GT(landscape::distance(a.signature, b.signature), 0.0);

  // A faster sweep is a different interaction in time-variant mode.
  Scene fast = quickScene();
  for (auto& k : fast.drivers[0].keyframes) k.time_seconds *= 0.5;
  options.seed.reset();
  const RunResult c = runScene(fast, options);
  EXPECT_GT(landscape::distance(a.signature, c.signature), 0.0);
}

}  // namespace
}  // namespace il::scenes

namespace il::scenes {
namespace {

/// The paper's speed experiment: the same sweep at 1x and 2x is told apart by time-variant
/// signatures (cells keep speed) and nearly merged by normalized ones (direction only).
TEST(Runner, TimeVariantSignaturesSeparateSpeedsNormalizedOnesDoNot) {
  double d[2];
  for (auto mode : {landscape::FieldMode::TimeVariant, landscape::FieldMode::Normalized}) {
    Scene slow = quickScene();
    slow.capture.duration_seconds = 4.0;
    slow.encoder.field_mode = mode;
    Scene fast = slow;
    for (auto& k : fast.drivers[0].keyframes) k.time_seconds *= 0.5;
    fast.capture.duration_seconds = 2.0;
    const RunResult a = runScene(slow, {}), b = runScene(fast, {});
    d[mode == landscape::FieldMode::Normalized] = landscape::distance(a.signature, b.signature);
  }
  EXPECT_GT(d[0], 3.0 * d[1]) << "time-variant " << d[0] << ", normalized " << d[1];
  std::printf("distance(1x, 2x): time-variant %.4f, normalized %.4f\n", d[0], d[1]);
}

}  // namespace
}  // namespace il::scenes

namespace il::scenes {
namespace {

/// Round trip through a file: a rigid capture written as a trajectory file and replayed by
/// a scene's replay driver gives the same signature as the rigid driver itself.
TEST(Runner, ReplayOfAWrittenTrajectoryReproducesTheSignature) {
  const Scene rigid = quickScene();
  const auto trajectory = kDir / "sweep.iltraj";
  {
    auto driver = makeDrivers(rigid, rigid.seed);
    drivers::TrajectoryWriter writer(trajectory);
    writer.writeFrame(0.0, driver->particles());
    for (int k = 1; k <= 80; ++k) {
      driver->advance(k * 0.025 - driver->timeSeconds());
      writer.writeFrame(k * 0.025, driver->particles());
    }
  }
  std::string text = readFile(rigid.source);
  const auto begin = text.find("\"drivers\"");
  const auto end = text.find("\"capture\"");
  text.replace(
      begin, end - begin,
      "\"drivers\": [{\"type\": \"replay\", \"file\": \"" + trajectory.string() + "\"}],\n  ");
  writeTextAtomically(kDir / "replay.json", text);
  Scene replay = loadScene(kDir / "replay.json");
  replay.capture.duration_seconds = rigid.capture.duration_seconds;

  const RunResult a = runScene(rigid, {}), b = runScene(replay, {});
  EXPECT_EQ(a.samples, b.samples);
  EXPECT_EQ(landscape::distance(a.signature, b.signature), 0.0);
  EXPECT_NE(a.signature.scene_hash, b.signature.scene_hash);
}

// Regression (faults): `-o` naming a file ran the whole simulation before failing; a failed
// run left a complete-looking signature beside partial files; a rerun left an older run's
// frames in the same series.
TEST(Runner, MergedBinsAreTheSignatureOfACoarserEncoder) {
  // Bins are equal intervals of [0, 1]: 16 bins merged in pairs are what 8 bins record.
  Scene fine = quickScene();
  fine.encoder.bins = 16;
  Scene coarse = fine;
  coarse.encoder.bins = 8;
  const landscape::Signature merged = landscape::mergeBins(runScene(fine, {}).signature, 2);
  const landscape::Signature direct = runScene(coarse, {}).signature;
  ASSERT_EQ(merged.spans.size(), direct.spans.size());
  for (std::size_t s = 0; s < direct.spans.size(); ++s) {
    for (int a = 0; a < landscape::kAttributeCount; ++a) {
      ASSERT_EQ(merged.spans[s].histograms[a].size(), direct.spans[s].histograms[a].size());
      for (std::size_t b = 0; b < direct.spans[s].histograms[a].size(); ++b) {
        EXPECT_NEAR(merged.spans[s].histograms[a][b], direct.spans[s].histograms[a][b], 1e-12);
      }
    }
  }
}

TEST(Runner, WallsThinnerThanTheFluidParticlesAreWarnedAbout) {
  Scene s = loadScene(resolveScenePath("pour_cup"));
  EXPECT_TRUE(planScene(s).warnings.empty());  // 0.02 m walls, r = 0.01 m
  s.object.transform.scale = 0.5;              // 0.01 m walls
  const std::vector<std::string> w = planScene(s).warnings;
  ASSERT_EQ(w.size(), 1u);
  EXPECT_NE(w[0].find("pour_cup.json: /drivers/0: the object's wall is thinner than the fluid "
                      "particles' diameter 2r = 0.02 m over 9"),
            std::string::npos)
      << w[0];
  EXPECT_NE(w[0].find("(median 0.00997 m there)"), std::string::npos) << w[0];
  // A finer fluid resolves the same walls.
  s.drivers[0].sph.solver.particle_radius = 0.005;
  EXPECT_TRUE(planScene(s).warnings.empty());
}

TEST(RunOutput, TheFolderIsCheckedBeforeAnythingRuns) {
  std::filesystem::create_directories(kDir);
  writeTextAtomically(kDir / "a_file", "x");
  RunOptions options;
  options.output_dir = kDir / "a_file";
  try {
    runScene(quickScene(), options);
    FAIL() << "ran into a file";
  } catch (const IoError& e) {
    EXPECT_NE(std::string(e.what()).find("the output folder is a file"), std::string::npos);
  }
}

TEST(RunOutput, ARerunReplacesTheProjectsFilesAndKeepsTheUsers) {
  const auto dir = kDir / "rerun";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir / "particles_0");
  writeTextAtomically(dir / "particles_0" / "fluid_000049.vtk", "an older run's frame");
  writeTextAtomically(dir / "particles_0" / "my_notes.txt", "the user's");
  writeTextAtomically(dir / "notes.txt", "the user's");
  writeTextAtomically(dir / "signature.sig", "an older run's");
  RunOptions options;
  options.output_dir = dir;
  const RunResult r = runScene(quickScene(), options);
  EXPECT_FALSE(std::filesystem::exists(dir / "particles_0" / "fluid_000049.vtk"));
  EXPECT_TRUE(std::filesystem::exists(dir / "particles_0" / "my_notes.txt"));
  EXPECT_TRUE(std::filesystem::exists(dir / "notes.txt"));
  EXPECT_FALSE(std::filesystem::exists(dir / ".incomplete"));
  EXPECT_EQ(landscape::signatureToJson(landscape::readSignature(dir / "signature.sig")),
            landscape::signatureToJson(r.signature));
}

/// A driver that fails part-way, as a solver that blows up does.
class FailingDriver : public drivers::MotionDriver {
 public:
  ParticleView particles() const override { return {ids_, x_, v_}; }
  bool finished() const override { return false; }
  std::string kind() const override { return "failing"; }

 protected:
  void onAdvance(double) override {
    if (timeSeconds() > 0.2) throw RuntimeFailure("failing driver: gave up at t = 0.2 s");
  }

 private:
  std::vector<ParticleId> ids_{1};
  std::vector<Vec3f> x_{Vec3f(0, 0, 1)}, v_{Vec3f(1, 0, 0)};
};

TEST(RunOutput, AFailedRunLeavesTheEarlierCompleteResultAsItWas) {
  const auto dir = kDir / "failed";
  std::filesystem::remove_all(dir);
  RunOptions options;
  options.output_dir = dir;
  runScene(quickScene(), options);
  const std::string signature = readFile(dir / "signature.sig");
  const std::string run = readFile(dir / "run.json");

  DriverRegistry registry;
  registry.add("failing", [](ObjectReader&, const DriverLoadContext&) {
    return DriverFactory(
        [](const DriverBuildContext&) { return std::make_unique<FailingDriver>(); });
  });
  const Scene failing =
      parseScene(R"({"object": {"mesh": "builtin:chair"}, "drivers": [{"type": "failing"}]})",
                 kDir / "failing.json", registry);
  EXPECT_THROW(runScene(failing, options), RuntimeFailure);
  EXPECT_EQ(readFile(dir / "signature.sig"), signature);
  EXPECT_EQ(readFile(dir / "run.json"), run);
  EXPECT_TRUE(std::filesystem::exists(dir / ".incomplete"));  // its partial files, if any
}

}  // namespace
}  // namespace il::scenes
