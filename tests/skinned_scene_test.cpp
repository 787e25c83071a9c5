// The "skinned" driver in scene files: parsing and its one-line errors, the library's human and
// hand scenes, animation files, and the paper's speed experiment through the whole pipeline.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>

#include "il/core/atomic_file.h"
#include "il/core/error.h"
#include "il/drivers/animation_loader.h"
#include "il/drivers/procedural_rig.h"
#include "il/drivers/skinned_driver.h"
#include "il/landscape/signature.h"
#include "il/scenes/runner.h"
#include "il/scenes/scene.h"

namespace il::scenes {
namespace {

const std::filesystem::path kDir = std::filesystem::path(IL_TEST_OUTPUT_DIR) / "skinned_scene";
const std::string kModels = "/usr/share/assimp/models/";

const char* const kLibraryScenes[] = {"sit_chair",     "sit_bench",    "sit_bed",
                                      "lie_bed",       "walk_floor",   "grasp_cup_side",
                                      "grasp_cup_top", "grasp_bottle", "pour_and_grasp_cup"};

/// A one-driver scene around a chair with the given driver JSON.
std::string sceneWith(const std::string& driver, const std::string& object = "builtin:chair") {
  return R"({ "object": { "mesh": ")" + object + R"(" }, "drivers": [ )" + driver +
         R"( ], "capture": { "duration_seconds": 1.0 },
             "landscape": { "sensors": { "sample_distance": 0.05 } } })";
}

/// The message of the ConfigError parsing `text` throws; fails the test when none is thrown.
std::string parseError(const std::string& text) {
  try {
    parseScene(text, kDir / "bad.json");
  } catch (const ConfigError& e) {
    return e.what();
  }
  ADD_FAILURE() << "no ConfigError for " << text;
  return {};
}

void expectOneLineWith(const std::string& message, std::initializer_list<const char*> parts) {
  EXPECT_EQ(message.find('\n'), std::string::npos) << message;
  EXPECT_NE(message.find("bad.json: "), std::string::npos) << message;
  for (const char* p : parts)
    EXPECT_NE(message.find(p), std::string::npos) << p << " in " << message;
}

TEST(SkinnedScene, LibraryScenesParse) {
  for (const char* name : kLibraryScenes) {
    SCOPED_TRACE(name);
    const Scene s = loadScene(resolveScenePath(name));
    bool skinned = false;
    for (const DriverSpec& d : s.drivers) skinned = skinned || d.type == "skinned";
    EXPECT_TRUE(skinned);
    EXPECT_FALSE(s.hash.empty());
  }
}

TEST(SkinnedScene, BadRigActionKeyOrFileGiveOneLineErrorsWithThePath) {
  expectOneLineWith(
      parseError(sceneWith(R"({ "type": "skinned", "rig": "robot", "action": "walk" })")),
      {"/drivers/0/rig", "'robot'", "humanoid, hand"});
  expectOneLineWith(
      parseError(sceneWith(R"({ "type": "skinned", "rig": "hand", "action": "sit_down" })")),
      {"/drivers/0/action", "'sit_down'", "side_grasp, top_grasp"});
  expectOneLineWith(parseError(sceneWith(R"({ "type": "skinned", "file": "no/such/walk.gltf" })")),
                    {"/drivers/0/file", "missing", "walk.gltf"});
  expectOneLineWith(parseError(sceneWith(R"({ "type": "skinned" })")), {"/drivers/0/rig", "file"});
  expectOneLineWith(parseError(sceneWith(
                        R"({ "type": "skinned", "rig": "humanoid", "action": "sit_down",
                             "seat_hieght_metres": 0.4 })")),
                    {"/drivers/0/seat_hieght_metres", "unknown key", "seat_height_metres"});
  expectOneLineWith(parseError(sceneWith(
                        R"({ "type": "skinned", "rig": "humanoid", "action": "sit_down",
                             "seat_from_object": true, "seat_height_metres": 0.4 })")),
                    {"/drivers/0/seat_height_metres", "seat_from_object"});
  expectOneLineWith(parseError(sceneWith(
                        R"({ "type": "skinned", "rig": "humanoid", "action": "walk",
                             "step_metres": 0.9 })")),
                    {"/drivers/0/step_metres", "0.9"});
  expectOneLineWith(parseError(sceneWith(
                        R"({ "type": "skinned", "rig": "humanoid", "action": "walk",
                             "speed_factor": -2 })")),
                    {"/drivers/0/speed_factor"});
  expectOneLineWith(parseError(sceneWith(R"({ "type": "skinned", "rig": "hand",
                             "action": "top_grasp", "target_base": [0, 0] })")),
                    {"/drivers/0/target_base", "3 numbers"});
  expectOneLineWith(parseError(sceneWith(R"({ "type": "skinned", "rig": "humanoid",
                             "action": "walk", "start_xy": [0, 0, 0] })")),
                    {"/drivers/0/start_xy", "2 numbers"});
  const std::string gltf = kModels + "glTF2/simple_skin/simple_skin.gltf";
  expectOneLineWith(
      parseError(sceneWith(R"({ "type": "skinned", "file": ")" + gltf + R"(", "clip": 1.5 })")),
      {"/drivers/0/clip", "name or a clip index"});
  expectOneLineWith(
      parseError(sceneWith(R"({ "type": "skinned", "file": ")" + gltf + R"(", "rig": "hand" })")),
      {"/drivers/0/file", "rig"});
}

TEST(SkinnedScene, DerivedParametersAreValidatedWhenTheDriverIsBuilt) {
  // A cup has no lying surface: the derived height (its inner bottom) is out of range.
  const Scene s =
      parseScene(sceneWith(R"({ "type": "skinned", "rig": "humanoid", "action": "lie_down",
                     "surface_from_object": true })",
                           "builtin:cup"),
                 kDir / "cup.json");
  try {
    makeDrivers(s, 1);
    FAIL();
  } catch (const ConfigError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("cup.json: /drivers/0/surface_height_metres"), std::string::npos) << m;
    EXPECT_EQ(m.find('\n'), std::string::npos);
  }
}

TEST(SkinnedScene, AnimationFileIsHashedAndRuns) {
  std::filesystem::create_directories(kDir);
  const auto copy = kDir / "skin.gltf";
  std::filesystem::copy_file(kModels + "glTF2/simple_skin/simple_skin.gltf", copy,
                             std::filesystem::copy_options::overwrite_existing);
  const std::string text =
      sceneWith(R"({ "type": "skinned", "file": "skin.gltf", "clip": 0, "units": "m",
                     "transform": { "translate": [0, 0, 0.2] }, "particle_count": 200,
                     "speed_factor": 2, "start_seconds": 0.5, "loop": true })",
                "builtin:box");
  const Scene a = parseScene(text, kDir / "file.json");
  ASSERT_EQ(a.drivers[0].file, std::filesystem::absolute(copy).lexically_normal());
  EXPECT_EQ(a.drivers[0].skinned.speed_factor, 2.0);
  EXPECT_EQ(a.drivers[0].skinned.start_seconds.value_or(-1), 0.5);
  EXPECT_TRUE(a.drivers[0].skinned.loop);
  {
    std::ofstream out(copy, std::ios::app);
    out << " ";
  }
  const Scene b = parseScene(text, kDir / "file.json");
  EXPECT_NE(a.hash, b.hash);  // the file's bytes are part of the scene's identity
  const RunResult r = runScene(b, {});
  EXPECT_GT(r.samples, 0u);
}

TEST(SkinnedScene, AnimationFilesAreYUpByDefaultAndTurnedOntoZ) {
  const std::string gltf = kModels + "glTF2/simple_skin/simple_skin.gltf";
  const auto mesh = [&](const std::string& up) {
    const std::string key = up.empty() ? "" : R"("up": ")" + up + R"(", )";
    const Scene s = parseScene(sceneWith(R"({ "type": "skinned", "file": ")" + gltf + R"(", )" +
                                         key + R"("transform": { "translate": [1, 2, 3] } })"),
                               kDir / "up.json");
    auto driver = makeDrivers(s, 1);
    return dynamic_cast<drivers::SkinnedMeshDriver&>(*driver).meshAtCurrentTime();
  };
  const TriangleMesh asIs = mesh("z"), byDefault = mesh(""), yUp = mesh("y"), xUp = mesh("x");
  ASSERT_GT(asIs.vertexCount(), 0u);
  ASSERT_EQ(byDefault.vertexCount(), asIs.vertexCount());
  const Vec3f t(1, 2, 3);  // the placement comes after the turn
  for (std::size_t v = 0; v < asIs.vertexCount(); ++v) {
    const Vec3f p = asIs.vertices[v] - t;  // the file's own coordinates
    // y up: +90 degrees about x takes (x, y, z) to (x, -z, y); x up: -90 about y, (-z, y, x).
    EXPECT_LT((byDefault.vertices[v] - t - Vec3f(p.x(), -p.z(), p.y())).norm(), 1e-5f) << v;
    EXPECT_EQ(yUp.vertices[v], byDefault.vertices[v]);
    EXPECT_LT((xUp.vertices[v] - t - Vec3f(-p.z(), p.y(), p.x())).norm(), 1e-5f) << v;
  }
  const std::string bad =
      parseError(sceneWith(R"({ "type": "skinned", "file": ")" + gltf + R"(", "up": "w" })"));
  EXPECT_NE(bad.find("/drivers/0/up"), std::string::npos) << bad;
}

// FBX records its unit and up axis; "auto" (the default) takes them, explicit values win.
// embedded_ascii/box.FBX is a 1.2 m box standing on z = 0 in a z-up, metre file
// (UnitScaleFactor 100 cm); edited copies say inches and y up, or a negative up axis.
TEST(SkinnedScene, FbxUnitsAndUpAxisComeFromTheFile) {
  const std::string original = readFile(kModels + "FBX/embedded_ascii/box.FBX");
  const auto edited = [&](const std::string& name, std::string text) {
    std::filesystem::create_directories(kDir);
    writeTextAtomically(kDir / name, text);
    return (kDir / name).string();
  };
  const auto replaced = [](std::string text, const std::string& from, const std::string& to) {
    const auto at = text.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    return text.replace(at, from.size(), to);
  };
  // World position of the model point p under the driver's settings for `keys`.
  const auto place = [&](const std::string& file, const std::string& keys, const Vec3f& p) {
    const Scene s =
        parseScene(sceneWith(R"({ "type": "skinned", "file": ")" + file + "\"" + keys + " }"),
                   kDir / "fbx.json");
    const drivers::SkinnedModel model = drivers::loadSkinnedModel(file);
    return Vec3f(skinnedDriverSettings(s.drivers[0], &model).world_from_model * p);
  };
  const std::string zUpMetres = kModels + "FBX/embedded_ascii/box.FBX";
  const Vec3f top(0.6f, 0.0f, 1.2f);  // a corner of the box's top, in the file
  EXPECT_LT((place(zUpMetres, "", top) - top).norm(), 1e-6f);  // already metres, z up
  EXPECT_LT((place(zUpMetres, R"(, "units": "cm")", top) - 0.01f * top).norm(), 1e-6f);
  // y up: +90 degrees about x takes (x, y, z) to (x, -z, y).
  EXPECT_LT((place(zUpMetres, R"(, "up": "y")", top) - Vec3f(0.6f, -1.2f, 0.0f)).norm(), 1e-6f);

  const std::string yUpInches = edited(
      "box_in_y.fbx",
      replaced(replaced(original, R"("UnitScaleFactor", "double", "Number", "",100)",
                        R"("UnitScaleFactor", "double", "Number", "",2.54)"),
               R"("UpAxis", "int", "Integer", "",2)", R"("UpAxis", "int", "Integer", "",1)"));
  const drivers::SkinnedModel inches = drivers::loadSkinnedModel(yUpInches);
  EXPECT_NEAR(inches.file_metres_per_unit, 0.0254, 1e-8);  // Assimp keeps a float
  EXPECT_EQ(inches.file_up_axis, 'y');
  EXPECT_LT((place(yUpInches, "", top) - 0.0254f * Vec3f(0.6f, -1.2f, 0.0f)).norm(), 1e-6f);
  EXPECT_LT((place(yUpInches, R"(, "units": "m", "up": "z")", top) - top).norm(), 1e-6f);

  const std::string upsideDown =
      edited("box_down.fbx", replaced(original, R"("UpAxisSign", "int", "Integer", "",1)",
                                      R"("UpAxisSign", "int", "Integer", "",-1)"));
  try {
    drivers::loadSkinnedModel(upsideDown);
    ADD_FAILURE() << "a -z up axis was accepted";
  } catch (const DataError& e) {
    EXPECT_NE(std::string(e.what()).find("box_down.fbx: its up axis is -z"), std::string::npos)
        << e.what();
  }
  // glTF records nothing: metres and y, as before.
  const drivers::SkinnedModel gltf =
      drivers::loadSkinnedModel(kModels + "glTF2/simple_skin/simple_skin.gltf");
  EXPECT_EQ(gltf.file_metres_per_unit, 0.0);
  EXPECT_EQ(gltf.file_up_axis, 0);
}

// The motion-particle sample is drawn from the scene's driver seed: by default the scene's
// own seed, so every run seed tracks the same particles; `"driver_seed": "run"` redraws it per
// run; particle_seed fixes one driver's (docs/scene_format.md).
TEST(SkinnedScene, DriverAndParticleSeedsDecideTheTrackedParticles) {
  const auto particles = [&](const std::string& extra, std::uint64_t runSeed,
                             const std::string& sceneKeys = "") {
    std::string text = sceneWith(
        R"({ "type": "skinned", "rig": "humanoid", "action": "sit_down", "seat_from_object": true, "particle_count": 300)" +
        extra + " }");
    text.insert(1, sceneKeys);
    const Scene s = parseScene(text, kDir / "seeded.json");
    auto driver = makeDrivers(s, runSeed);
    const auto p = driver->particles().positions;
    return std::vector<Vec3f>(p.begin(), p.end());
  };
  EXPECT_EQ(particles("", 1), particles("", 2));
  EXPECT_NE(particles("", 1), particles("", 1, R"("seed": 2, )"));
  EXPECT_NE(particles("", 1), particles("", 1, R"("driver_seed": 7, )"));
  EXPECT_NE(particles("", 1, R"("driver_seed": "run", )"),
            particles("", 2, R"("driver_seed": "run", )"));
  EXPECT_EQ(particles(R"(, "particle_seed": 5)", 1, R"("driver_seed": "run", )"),
            particles(R"(, "particle_seed": 5)", 2, R"("driver_seed": "run", )"));
  EXPECT_NE(particles(R"(, "particle_seed": 5)", 1), particles(R"(, "particle_seed": 6)", 1));
  const std::string bad = parseError(sceneWith(
      R"({ "type": "skinned", "rig": "humanoid", "action": "sit_down", "particle_seed": -1 })"));
  EXPECT_NE(bad.find("particle_seed"), std::string::npos) << bad;
  std::string badSeed =
      sceneWith(R"({ "type": "skinned", "rig": "humanoid", "action": "sit_down" })");
  badSeed.insert(1, R"("driver_seed": "each", )");
  EXPECT_NE(parseError(badSeed).find(R"(/driver_seed is "each" (valid: an integer >= 0 or "run"))"),
            std::string::npos)
      << parseError(badSeed);
}

/// Mean particle speed of a driver over its whole run at the capture step.
double meanSpeed(drivers::SkinnedMeshDriver& d, double& seconds) {
  double sum = 0;
  std::size_t n = 0;
  while (!d.finished()) {
    d.advance(0.025);
    for (const Vec3f& v : d.particles().velocities) sum += v.norm();
    n += d.particles().size();
  }
  seconds = d.timeSeconds();
  return sum / static_cast<double>(n);
}

TEST(SkinnedScene, SpeedFactorTwoHalvesTheClipAndDoublesParticleSpeed) {
  drivers::SitDownAction a;
  drivers::SkinnedDriverSettings settings;
  settings.particle_count = 500;
  drivers::SkinnedMeshDriver one(drivers::humanoidSitDown(a), settings);
  a.speed_factor = 2;
  drivers::SkinnedMeshDriver two(drivers::humanoidSitDown(a), settings);
  double t1 = 0, t2 = 0;
  const double v1 = meanSpeed(one, t1), v2 = meanSpeed(two, t2);
  std::printf("mean particle speed 1x %.3f m/s, 2x %.3f m/s\n", v1, v2);
  EXPECT_NEAR(t2, 0.5 * t1, 0.03);
  EXPECT_NEAR(v2 / v1, 2.0, 0.05);
  // A 1x clip played by the driver at 2x moves exactly as the 2x clip does (the scene format
  // plays rig clips that way).
  drivers::SitDownAction fast;
  fast.speed_factor = 2;
  drivers::SkinnedMeshDriver authored(drivers::humanoidSitDown(fast), settings);
  drivers::SkinnedDriverSettings twice = settings;
  twice.speed_factor = 2;
  drivers::SkinnedMeshDriver played(drivers::humanoidSitDown({}), twice);
  for (int k = 0; k < 40; ++k) {
    played.advance(0.025);
    authored.advance(0.025);
  }
  float worst = 0;
  for (std::size_t i = 0; i < played.particles().size(); ++i) {
    worst = std::max(
        worst, (played.particles().velocities[i] - authored.particles().velocities[i]).norm());
  }
  EXPECT_LT(worst, 2e-3f);
}

/// sit_chair with fewer particles, at the given speed and field mode.
landscape::Signature sitSignature(double speed, landscape::FieldMode mode) {
  Scene s = loadScene(resolveScenePath("sit_chair"));
  s.drivers[0].skinned.speed_factor = speed;
  s.drivers[0].particle_count = 1000;
  s.encoder.field_mode = mode;
  return runScene(s, {}).signature;
}

TEST(SkinnedScene, FasterSitIsFartherInTimeVariantModeThanNormalized) {
  using landscape::FieldMode;
  const auto tv1 = sitSignature(1, FieldMode::TimeVariant),
             tv2 = sitSignature(2, FieldMode::TimeVariant);
  const auto n1 = sitSignature(1, FieldMode::Normalized),
             n2 = sitSignature(2, FieldMode::Normalized);
  EXPECT_GT(tv1.full().active_sensors, 10u);
  const double dTimeVariant = landscape::distance(tv1, tv2);
  const double dNormalized = landscape::distance(n1, n2);
  RecordProperty("distance_time_variant", std::to_string(dTimeVariant));
  RecordProperty("distance_normalized", std::to_string(dNormalized));
  std::printf("sit 1x vs 2x: time-variant %.4f, normalized %.4f\n", dTimeVariant, dNormalized);
  EXPECT_GT(dTimeVariant, 0.0);
  EXPECT_LT(dNormalized, dTimeVariant);
}

}  // namespace
}  // namespace il::scenes
