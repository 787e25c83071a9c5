#include "il/scenes/scene.h"

#include <gtest/gtest.h>

#include <filesystem>

#include <nlohmann/json.hpp>

#include "il/core/atomic_file.h"
#include "il/core/error.h"

namespace il::scenes {
namespace {

const std::filesystem::path kDir = std::filesystem::path(IL_TEST_OUTPUT_DIR) / "scene";

std::string minimalScene(const std::string& objectMesh = "builtin:chair") {
  return R"({
    "object": { "mesh": ")" +
         objectMesh + R"(" },
    "drivers": [ { "type": "rigid", "mesh": "builtin:sphere",
                   "keyframes": [ { "time_seconds": 0 }, { "time_seconds": 1, "translate": [1, 0, 0] } ] } ]
  })";
}

/// Expects `text` to fail to parse with the given exception type and message fragment.
template <typename E>
void expectError(const std::string& text, const std::string& needle) {
  // One file per test: ctest runs the tests of this file as parallel processes (-j2), and a
  // shared bad.json was rewritten by one test while another was reading it.
  const auto path =
      kDir /
      (std::string(testing::UnitTest::GetInstance()->current_test_info()->name()) + "/bad.json");
  writeTextAtomically(path, text);
  try {
    loadScene(path);
    FAIL() << "expected an error containing '" << needle << "'";
  } catch (const E& e) {
    EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
  }
}

TEST(Scene, LibrarySceneLoadsWithItsSettings) {
  const Scene s = loadScene(resolveScenePath("sweep_chair"));
  EXPECT_EQ(s.name, "sweep_chair");
  ASSERT_EQ(s.drivers.size(), 1u);
  EXPECT_EQ(s.drivers[0].type, "rigid");
  EXPECT_EQ(s.drivers[0].keyframes.size(), 4u);
  EXPECT_EQ(s.capture.dt_seconds, 0.025);
  EXPECT_EQ(s.encoder.field_resolution, 8);
  EXPECT_EQ(s.hash.size(), 16u);
  EXPECT_GT(s.object.load().triangleCount(), 0u);
}

TEST(Scene, DefaultsFollowThePaper) {
  writeTextAtomically(kDir / "min.json", minimalScene());
  const Scene s = loadScene(kDir / "min.json");
  EXPECT_EQ(s.name, "min");
  EXPECT_EQ(s.drivers[0].particle_count, 2000u);
  EXPECT_FLOAT_EQ(s.sensors.sample_distance, 0.1f);
  EXPECT_EQ(s.sensors.max_depth, 8);
  EXPECT_EQ(s.encoder.field_resolution, 8);
  EXPECT_EQ(s.capture.dt_seconds, 0.025);
}

// Regression (hostile input): integers were truncated to the setting's type, so
// max_depth 2^32 + 1 became depth 1 and time_spans 2^53 + 1 one span.
TEST(Scene, IntegersOutsideTheSettingsRangeAreErrors) {
  std::string depth = minimalScene();
  depth.insert(depth.rfind('}'), R"(, "landscape": {"sensors": {"max_depth": 4294967297}})");
  expectError<ConfigError>(depth, "/landscape/sensors/max_depth is 4294967297, outside the range");
  std::string spans = minimalScene();
  spans.insert(spans.rfind('}'), R"(, "landscape": {"encoder": {"time_spans": 9007199254740993}})");
  expectError<ConfigError>(spans, "/landscape/encoder/time_spans is 9007199254740993, outside");
  std::string negative = minimalScene();
  negative.insert(negative.rfind('}'), R"(, "landscape": {"encoder": {"bins": -4294967290}})");
  expectError<ConfigError>(negative, "/landscape/encoder/bins is -4294967290, outside");
}

// Regression (hostile input): a repeated key silently took the last value.
TEST(Scene, DuplicateKeysAreErrorsNamingTheJsonPath) {
  std::string top = minimalScene();
  top.insert(top.rfind('}'), R"(, "seed": 1, "seed": 2)");
  expectError<IoError>(top, "/seed: duplicate key");
  expectError<IoError>(
      R"({"object": {"mesh": "builtin:box"}, "drivers": [{"type": "rigid"}, {"type": "rigid", "mesh": "a", "type": "sph"}]})",
      "/drivers/1/type: duplicate key");
  // The same key in sibling objects is no duplicate.
  std::string siblings = minimalScene();
  siblings.insert(
      siblings.rfind('}'),
      R"(, "capture": {"dt_seconds": 0.025}, "landscape": {"encoder": {"bins": 16}, "sensors": {"max_depth": 8}})");
  EXPECT_NO_THROW(parseScene(siblings, "siblings.json"));
}

TEST(Scene, UnknownAndIllTypedKeysNameTheJsonPath) {
  std::string typo = minimalScene();
  typo.replace(typo.find("\"translate\""), 11, "\"tranlate\"");
  expectError<ConfigError>(typo, "/drivers/0/keyframes/1/tranlate: unknown key");
  std::string extra = minimalScene();
  extra.insert(extra.rfind('}'), R"(, "colour": 1)");
  expectError<ConfigError>(extra, "/colour: unknown key");
  std::string badType = minimalScene();
  badType.insert(badType.rfind('}'), R"(, "landscape": {"encoder": {"bins": "16"}})");
  expectError<ConfigError>(badType, "/landscape/encoder/bins must be an integer");
  std::string badValue = minimalScene();
  badValue.insert(badValue.rfind('}'), R"(, "capture": {"dt_seconds": -1})");
  expectError<ConfigError>(badValue, "dt_seconds");
  std::string badMode = minimalScene();
  badMode.insert(badMode.rfind('}'), R"(, "landscape": {"encoder": {"field_mode": "fast"}})");
  expectError<ConfigError>(badMode, "/landscape/encoder/field_mode");
  expectError<ConfigError>(R"({"object": {"mesh": "builtin:box"}, "drivers": [{"type": "warp"}]})",
                           "/drivers/0/type");
  expectError<ConfigError>(R"({"drivers": []})", "/object/mesh is required");
  // Another kind of file says what it is.
  expectError<ConfigError>(R"({"template": "sit_chair", "objects": []})",
                           "a dataset spec, not a scene (`landscape dataset` runs it)");
  expectError<ConfigError>(R"({"format": "interaction-landscape-signature"})",
                           "a signature, not a scene");
  expectError<IoError>("{ \"object\": ", "not valid JSON");
  // A number beyond double range is nlohmann's out_of_range, not a parse_error.
  std::string overflow = minimalScene();
  overflow.replace(overflow.find("\"translate\": [1, 0, 0]"), 22, "\"translate\": [1e999, 0, 0]");
  expectError<IoError>(overflow, "bad.json: not valid JSON");
  EXPECT_THROW(loadScene(kDir / "missing.json"), IoError);
}

TEST(Scene, MissingEmptyAndNanMeshesGiveTheirErrors) {
  expectError<IoError>(minimalScene("no_such_mesh.obj"), "no_such_mesh.obj");
  expectError<IoError>(R"({ "object": { "mesh": "builtin:cup" }, "drivers": [ { "type": "sph",
                           "boundaries": [ { "mesh": "no_tank.obj", "container": true } ] } ] })",
                       "/drivers/0/boundaries/0/mesh: ");
  expectError<IoError>(minimalScene("no_such_mesh.obj"), "no_such_mesh.obj: no such file");
  writeTextAtomically(kDir / "empty.obj", "# nothing\n");
  writeTextAtomically(kDir / "empty.json", minimalScene("empty.obj"));
  EXPECT_THROW(loadScene(kDir / "empty.json").object.load(), DataError);
  writeTextAtomically(kDir / "nan.obj", "v 0 0 0\nv 1 0 0\nv nan 1 0\nf 1 2 3\n");
  writeTextAtomically(kDir / "nan.json", minimalScene("nan.obj"));
  EXPECT_THROW(loadScene(kDir / "nan.json").object.load(), DataError);
  expectError<ConfigError>(minimalScene("builtin:teapot"), "/object/mesh names unknown builtin");
}

// Found by tests/fuzz (scene_fuzz; corpus scene/crash_name_too_long*.json): a file name
// longer than NAME_MAX made std::filesystem throw its own filesystem_error out of the reader.
TEST(Scene, NamesTooLongForTheSystemAreMissingFiles) {
  const std::string tooLong(300, 'a');
  expectError<IoError>(minimalScene(tooLong + ".obj"), tooLong + ".obj: no such file");
  expectError<ConfigError>(R"({ "object": { "mesh": "builtin:chair" },
                                "drivers": [ { "type": "skinned", "file": ")" +
                               tooLong + R"(.bvh" } ] })",
                           "/drivers/0/file names a missing file");
  EXPECT_THROW(loadScene(kDir / (tooLong + ".json")), IoError);
  EXPECT_THROW(resolveScenePath(tooLong), IoError);
}

TEST(Scene, HashChangesWithTheMeshFileContents) {
  writeTextAtomically(kDir / "tri.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
  writeTextAtomically(kDir / "tri.json", minimalScene("tri.obj"));
  const std::string before = loadScene(kDir / "tri.json").hash;
  EXPECT_EQ(loadScene(kDir / "tri.json").hash, before);
  writeTextAtomically(kDir / "tri.obj", "v 0 0 0\nv 2 0 0\nv 0 1 0\nf 1 2 3\n");
  EXPECT_NE(loadScene(kDir / "tri.json").hash, before);
}

}  // namespace
}  // namespace il::scenes

namespace il::scenes {
namespace {

TEST(Scene, SphDriverKeysAndTheirErrorsNameTheJsonPath) {
  const std::string head =
      R"({ "object": { "mesh": "builtin:cup" }, "drivers": [ { "type": "sph", )";
  const std::string nozzle = R"("emitters": [ { "type": "nozzle", "centre": [0, 0, 0.4] }, )";
  writeTextAtomically(kDir / "sph.json",
                      head + nozzle + R"({ "type": "box", "min": [0,0,0], "max": [1,1,1] } ],
                        "solver": { "particle_radius": 0.01 }, "tracked_particle_count": 100,
                        "boundaries": [ { "box": { "min": [-1,-1,-1], "max": [1,1,1] }, "container": true } ],
                        "stirrer": { "mesh": "builtin:paddle", "keyframes": [ { "time_seconds": 0 } ] } } ] })");
  const Scene s = loadScene(kDir / "sph.json");
  ASSERT_EQ(s.drivers[0].type, "sph");
  EXPECT_EQ(s.drivers[0].sph.emitters.size(), 2u);
  EXPECT_DOUBLE_EQ(s.drivers[0].sph.solver.particle_radius, 0.01);
  EXPECT_EQ(s.drivers[0].sph.tracked_particle_count, 100u);
  EXPECT_TRUE(s.drivers[0].boundaries[0].container);
  EXPECT_EQ(s.drivers[0].sph.stirrer_keyframes.size(), 1u);

  expectError<ConfigError>(
      head + nozzle +
          R"({ "type": "box", "min": [0,0,0], "max": [1,1,1], "rate_per_second": -5 } ] } ] })",
      "/drivers/0/emitters/1/rate_per_second");
  expectError<ConfigError>(
      head + nozzle + R"({ "type": "box", "min": [0,0,0], "max": [1,1,1], "rate": 5 } ] } ] })",
      "/drivers/0/emitters/1/rate: unknown key");
  expectError<ConfigError>(head + R"("solver": { "viscosty": 0.1 } } ] })",
                           "/drivers/0/solver/viscosty: unknown key");
  expectError<ConfigError>(head + R"("solver": { "particle_radius": -1 } } ] })",
                           "/drivers/0/solver/particle_radius");
  expectError<ConfigError>(
      head + R"("wind_tunnel": { "min": [0,0,0], "max": [1,1,1], "walls": "periodic" } } ] })",
      "/drivers/0/wind_tunnel/walls");
  expectError<ConfigError>(head + R"("emitters": [ { "type": "hose" } ] } ] })",
                           "/drivers/0/emitters/0/type");
  expectError<ConfigError>(head + R"("kill_box": { "min": [0,0,0] } } ] })",
                           "/drivers/0/kill_box/max is required");
}

TEST(Scene, FluidLibraryScenesLoad) {
  for (const char* name : {"pour_cup", "stir_cup", "wind_car", "dam_break"}) {
    const Scene s = loadScene(resolveScenePath(name));
    EXPECT_EQ(s.drivers[0].type, "sph") << name;
  }
}

}  // namespace
}  // namespace il::scenes

namespace il::scenes {
namespace {

TEST(SceneOverrides, SetValuesAddKeysAndRefuseWhatCannotBeSet) {
  const std::string text =
      R"({"object": {"mesh": "builtin:chair"}, "drivers": [{"type": "rigid", "mesh": "builtin:box",
          "keyframes": [{"time_seconds": 0}]}], "a/b": 1})";
  const auto set = [&](std::vector<std::string> overrides) {
    return nlohmann::json::parse(applyOverrides(text, overrides, "s.json"));
  };
  const auto j = set({"object/mesh=builtin:cup", "/drivers/0/particle_count=500",
                      "capture/duration_seconds=1.5", "a~1b=[1, 2]", "drivers/0/mesh=\"x=y\""});
  EXPECT_EQ(j["object"]["mesh"], "builtin:cup");  // not JSON: the text as a string
  EXPECT_EQ(j["drivers"][0]["particle_count"], 500);
  EXPECT_EQ(j["capture"]["duration_seconds"], 1.5);    // a missing object is added
  EXPECT_EQ(j["a/b"], nlohmann::json::array({1, 2}));  // ~1 is '/'
  EXPECT_EQ(j["drivers"][0]["mesh"], "x=y");           // the first '=' splits
  EXPECT_EQ(applyOverrides(text, {}, "s.json"), text);
  const auto refused = [&](const std::string& item, const std::string& says) {
    try {
      applyOverrides(text, {item}, "s.json");
      ADD_FAILURE() << item << ": no error";
    } catch (const ConfigError& e) {
      EXPECT_NE(std::string(e.what()).find(says), std::string::npos) << e.what();
    }
  };
  refused("drivers/1/mesh=x", "/drivers has 1 elements; no element '1'");
  refused("drivers/first/mesh=x", "no element 'first'");
  refused("object/mesh/name=x", "/object/mesh is string, not an object or array");
  refused("=1", "expected pointer=value");
  refused("capture//dt=1", "empty key");
  // The result is validated as a file: a misspelt key is an unknown key.
  EXPECT_THROW(parseScene(applyOverrides(text, {"capture/durations=1"}, "s.json"), "s.json"),
               ConfigError);
}

}  // namespace
}  // namespace il::scenes
