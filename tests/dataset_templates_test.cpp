// Datasets whose objects run different scene templates (sit / lie / walk in one dataset):
// runs, resume and merge, per-object templates in spec files, and templates that cannot be
// compared.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "dataset_test_util.h"
#include "il/core/atomic_file.h"
#include "il/core/error.h"
#include "il/scenes/dataset.h"

namespace il::scenes {
namespace {

using namespace dataset_tests;
namespace fs = std::filesystem;

/// A second template for mixed datasets: the ball sweeps the other way, low and slow.
/// `sensors` and `encoder` are the JSON of its landscape settings (the first template's by
/// default, so the two are comparable).
fs::path otherTemplate(
    const std::string& file, const std::string& name,
    const std::string& sensors = R"({ "sample_distance": 0.08, "max_depth": 6 })",
    const std::string& encoder = "{}", double dt = 0.025) {
  const fs::path p = kDir / "inputs" / file;
  writeText(p, R"({
  "name": ")" + name +
                   R"(", "seed": 3,
  "object": { "mesh": "builtin:box" },
  "interaction_space": { "margin": 0.4 },
  "drivers": [ { "type": "rigid", "mesh": "builtin:sphere", "particle_count": 300,
    "keyframes": [ { "time_seconds": 0.0, "translate": [-0.8, 0.3, 0.2] },
                   { "time_seconds": 0.5, "translate": [0.6, -0.2, 0.25] } ] } ],
  "capture": { "dt_seconds": )" +
                   std::to_string(dt) + R"(, "duration_seconds": 0.5 },
  "landscape": { "sensors": )" +
                   sensors + R"(, "encoder": )" + encoder + R"( }
})");
  return p;
}

/// Box and cylinder under the default template, the cylinder and the box again under the
/// other: 4 items, one object under two templates.
DatasetSpec mixedSpec() {
  DatasetSpec spec;
  spec.template_scene = templateScene();
  spec.seed = 7;
  const fs::path other = otherTemplate("other.json", "dataset_test_other");
  for (const auto& [o, t] : {std::pair<const char*, fs::path>{"builtin:box", {}},
                             {"builtin:cylinder", other},
                             {"builtin:box", other},
                             {"builtin:sphere", {}}}) {
    DatasetObject obj = expandObjects(o)[0];
    obj.template_scene = t;
    spec.objects.push_back(obj);
  }
  return spec;
}

std::vector<nlohmann::json> indexLines(const fs::path& dir) {
  std::vector<nlohmann::json> out;
  std::istringstream in(readFile(dir / "index.jsonl"));
  for (std::string line; std::getline(in, line);) out.push_back(nlohmann::json::parse(line));
  return out;
}

TEST(DatasetTemplates, MixedTemplatesRunResumeAndMerge) {
  const fs::path ref = kDir / "mixed_ref", dir = kDir / "mixed", a = kDir / "mixed_0",
                 b = kDir / "mixed_1", merged = kDir / "mixed_merged", single = kDir / "single";
  for (const auto& d : {ref, dir, a, b, merged, single}) fs::remove_all(d);
  const DatasetSpec spec = mixedSpec();
  EXPECT_EQ(run(spec, ref).done, 4u);
  const auto lines = indexLines(ref);
  ASSERT_EQ(lines.size(), 4u);
  EXPECT_EQ(lines[0]["template"], "dataset_test");
  EXPECT_EQ(lines[1]["template"], "dataset_test_other");
  EXPECT_EQ(lines[2]["template"], "dataset_test_other");
  EXPECT_EQ(lines[3]["template"], "dataset_test");
  // One object under two templates: two items, the same seed, different scenes and motion.
  EXPECT_EQ(lines[0]["seed"], lines[2]["seed"]);
  EXPECT_NE(lines[0]["scene_hash"], lines[2]["scene_hash"]);
  EXPECT_NE(readFile(ref / lines[0]["signature"].get<std::string>()),
            readFile(ref / lines[2]["signature"].get<std::string>()));
  const auto m = nlohmann::json::parse(readFile(ref / "dataset.json"));
  ASSERT_EQ(m["templates"].size(), 2u);
  EXPECT_EQ(m["objects"][1]["template"], "dataset_test_other");
  EXPECT_EQ(nlohmann::json::parse(readFile(ref / "items" / lines[1]["item"].get<std::string>() /
                                           "item.json"))["template"],
            "dataset_test_other");

  // Independent truth: the cylinder's item equals a dataset with the other template only.
  DatasetSpec alone;
  alone.template_scene = spec.objects[1].template_scene;
  alone.seed = spec.seed;
  alone.objects = {expandObjects("builtin:cylinder")[0]};
  EXPECT_EQ(run(alone, single).done, 1u);
  EXPECT_EQ(readFile(single / indexLines(single)[0]["signature"].get<std::string>()),
            readFile(ref / lines[1]["signature"].get<std::string>()));

  // Killed after two items, resumed: the same dataset as the uninterrupted run.
  struct Killed {};
  EXPECT_THROW(run(spec, dir, {},
                   [](const ItemRecord&, std::size_t finished, std::size_t) {
                     if (finished == 2) throw Killed{};
                   }),
               Killed);
  const DatasetSummary s = run(spec, dir);
  EXPECT_EQ(s.skipped, 2u);
  EXPECT_EQ(s.done, 2u);
  EXPECT_EQ(readFile(ref / "index.jsonl"), readFile(dir / "index.jsonl"));
  EXPECT_EQ(readFile(ref / "dataset.json"), readFile(dir / "dataset.json"));
  for (const auto& line : lines) {
    const std::string sig = line["signature"].get<std::string>();
    EXPECT_EQ(readFile(ref / sig), readFile(dir / sig)) << sig;
  }
  // Shards of a mixed dataset merge into the unsharded run.
  run(spec, a, {0, 2});
  run(spec, b, {1, 2});
  EXPECT_EQ(mergeDatasets({a, b}, merged).done, 4u);
  EXPECT_EQ(readFile(ref / "index.jsonl"), readFile(merged / "index.jsonl"));
  EXPECT_EQ(readFile(ref / "dataset.json"), readFile(merged / "dataset.json"));
  // Moving an object to another template makes another dataset: the folder refuses it.
  DatasetSpec moved = spec;
  moved.objects[3].template_scene = spec.objects[1].template_scene;
  EXPECT_THROW(run(moved, dir), ConfigError);
  // The same object twice under one template is an error; under two templates it is not.
  DatasetSpec twice = spec;
  twice.objects[2].template_scene.clear();
  EXPECT_THROW(twice.validate("t"), ConfigError);
}

TEST(DatasetTemplates, SpecFilePerObjectTemplate) {
  const fs::path root = kDir / "inputs";
  templateScene();
  otherTemplate("other.json", "dataset_test_other");
  writeText(root / "mixed_spec.json", R"({
  "template": "template.json",
  "objects": [ { "object": "builtin:box", "template": "template.json" },
               { "object": "builtin:cylinder", "template": "other.json", "label": "can" },
               "builtin:sphere" ]
})");
  const DatasetSpec spec = loadDatasetSpec(root / "mixed_spec.json");
  ASSERT_EQ(spec.objects.size(), 3u);
  // Naming the default template is the same as leaving it out.
  EXPECT_TRUE(spec.objects[0].template_scene.empty());
  EXPECT_EQ(spec.objects[1].template_scene, fs::absolute(root / "other.json").lexically_normal());
  EXPECT_EQ(spec.objects[1].label, "can");
  EXPECT_TRUE(spec.objects[2].template_scene.empty());
  EXPECT_EQ(spec.templates().size(), 2u);
  writeText(root / "bad_spec.json", R"({ "template": "template.json",
  "objects": [ { "object": "builtin:box", "template": "no_such.json" } ] })");
  EXPECT_THROW(loadDatasetSpec(root / "bad_spec.json"), Error);
}

TEST(DatasetTemplates, IncomparableTemplatesAreRefusedNamingBoth) {
  const fs::path dir = kDir / "incomparable";
  const auto expectRefused = [&](const fs::path& other, const std::string& key,
                                 const std::string& values) {
    fs::remove_all(dir);
    DatasetSpec spec = mixedSpec();
    spec.objects[1].template_scene = other;
    bool ran = false;
    try {
      run(spec, dir, {}, [&](const ItemRecord&, std::size_t, std::size_t) { ran = true; });
      ADD_FAILURE() << "no error for " << other;
    } catch (const ConfigError& e) {
      const std::string what = e.what();
      EXPECT_NE(what.find("template.json"), std::string::npos) << what;
      EXPECT_NE(what.find(other.filename().string()), std::string::npos) << what;
      EXPECT_NE(what.find(key), std::string::npos) << what;
      EXPECT_NE(what.find(values), std::string::npos) << what;
      EXPECT_EQ(what.find('\n'), std::string::npos) << what;
    }
    EXPECT_FALSE(ran);  // refused before any item
    EXPECT_FALSE(fs::exists(dir / "items"));
    // Unless the spec allows it.
    spec.allow_mixed_settings = true;
    EXPECT_EQ(run(spec, dir).done, 4u);
  };
  expectRefused(
      otherTemplate("coarse.json", "coarse", R"({ "sample_distance": 0.1, "max_depth": 6 })"),
      "/landscape/sensors/sample_distance", "0.08 vs 0.1");
  expectRefused(
      otherTemplate("deep.json", "deep", R"({ "sample_distance": 0.08, "max_depth": 7 })"),
      "/landscape/sensors/max_depth", "6 vs 7");
  expectRefused(otherTemplate("bins.json", "bins", R"({ "sample_distance": 0.08, "max_depth": 6 })",
                              R"({ "bins": 8 })"),
                "/landscape/encoder/bins", "16 vs 8");
  expectRefused(otherTemplate("res.json", "res", R"({ "sample_distance": 0.08, "max_depth": 6 })",
                              R"({ "field_resolution": 4 })"),
                "/landscape/encoder/field_resolution", "8 vs 4");
  expectRefused(otherTemplate("mode.json", "mode", R"({ "sample_distance": 0.08, "max_depth": 6 })",
                              R"({ "field_mode": "normalized" })"),
                "/landscape/encoder/field_mode", "time_variant vs normalized");
  expectRefused(
      otherTemplate("spans.json", "spans", R"({ "sample_distance": 0.08, "max_depth": 6 })",
                    R"({ "time_spans": 4 })"),
      "/landscape/encoder/time_spans", "8 vs 4");
  expectRefused(
      otherTemplate("scales.json", "scales", R"({ "sample_distance": 0.08, "max_depth": 6 })",
                    R"({ "scales": { "dilatation": 2 } })"),
      "/landscape/encoder/scales/dilatation", "1 vs 2");
  expectRefused(
      otherTemplate("dt.json", "dt", R"({ "sample_distance": 0.08, "max_depth": 6 })", "{}", 0.05),
      "/capture/dt_seconds", "0.025 vs 0.05");

  // The dataset's field-mode override makes templates of different modes comparable.
  fs::remove_all(dir);
  DatasetSpec spec = mixedSpec();
  spec.objects[1].template_scene =
      otherTemplate("mode.json", "mode", R"({ "sample_distance": 0.08, "max_depth": 6 })",
                    R"({ "field_mode": "normalized" })");
  spec.field_mode = landscape::FieldMode::Normalized;
  EXPECT_EQ(run(spec, dir).done, 4u);

  // Two template files with one scene name would make the index ambiguous.
  fs::remove_all(dir);
  spec = mixedSpec();
  spec.objects[1].template_scene = otherTemplate("same_name.json", "dataset_test");
  try {
    run(spec, dir);
    ADD_FAILURE() << "two templates named alike ran";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("same_name.json"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace il::scenes
