// Dataset runs: globs, labels, resume after a kill, shards and merge, failed items, spec
// files. Mixed templates are in dataset_templates_test.cpp, status and stability in
// dataset_status_test.cpp.
#include "il/scenes/dataset.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <sstream>

#include <nlohmann/json.hpp>

#include "dataset_test_util.h"
#include "il/core/atomic_file.h"
#include "il/core/error.h"
#include "il/core/folder_lock.h"
#include "il/core/mesh_probes.h"
#include "il/scenes/dataset_folder.h"
#include "il/scenes/dataset_status.h"

namespace il::scenes {
namespace {

using namespace dataset_tests;
namespace fs = std::filesystem;

TEST(DatasetGlob, RecursiveAndSingleLevelMatchesAreSorted) {
  const fs::path root = kDir / "glob";
  fs::remove_all(root);
  for (const char* f : {"t/a.obj", "t/x/b.obj", "t/x/y/c.obj", "t/x/y/d.txt", "t/.hidden/e.obj",
                        "t/z/B.obj", "t/x/.f.obj"}) {
    writeText(root / f, "");
  }
  EXPECT_EQ(globFiles("t/**/*.obj", root),
            (std::vector<std::string>{"t/a.obj", "t/x/b.obj", "t/x/y/c.obj", "t/z/B.obj"}));
  EXPECT_EQ(globFiles("t/*/*.obj", root), (std::vector<std::string>{"t/x/b.obj", "t/z/B.obj"}));
  EXPECT_EQ(globFiles("t/x/?.obj", root), (std::vector<std::string>{"t/x/b.obj"}));
  EXPECT_EQ(globFiles("t/**/y/*", root), (std::vector<std::string>{"t/x/y/c.obj", "t/x/y/d.txt"}));
  EXPECT_EQ(globFiles("t/**", root).size(), 5u);
  const auto abs = globFiles((root / "t/*.obj").string());
  ASSERT_EQ(abs.size(), 1u);
  EXPECT_EQ(fs::path(abs[0]), root / "t/a.obj");
  EXPECT_THROW(expandObjects("t/**/*.stl", root), ConfigError);
  // Default labels: the parent folder.
  const auto objects = expandObjects("t/**/*.obj", root);
  EXPECT_EQ(objects[1].label, "x");
  EXPECT_EQ(expandObjects("builtin:cup_handle?seed=3")[0].label, "cup_handle");
}

TEST(DatasetLabels, CsvAppliesAndMalformedFilesNameTheLine) {
  const fs::path root = kDir / "labels";
  fs::remove_all(root);
  writeText(root / "m" / "a.obj", "");
  writeText(root / "m" / "b, c.obj", "");
  auto objects = expandObjects("m/*.obj", root);
  auto more = expandObjects("builtin:box");
  objects.insert(objects.end(), more.begin(), more.end());
  writeText(root / "labels.csv",
            "Object,Label\n# comment\nm/a.obj,holder\r\n\"m/b, c.obj\",shedder\nbuiltin:box,solid\n"
            "m/none.obj,x\n");
  EXPECT_EQ(applyLabels(root / "labels.csv", objects), 1u);  // m/none.obj names no object
  EXPECT_EQ(objects[0].label, "holder");
  EXPECT_EQ(objects[1].label, "shedder");
  EXPECT_EQ(objects[2].label, "solid");

  const auto expectError = [&](const std::string& text, const std::string& needle) {
    writeText(root / "bad.csv", text);
    try {
      applyLabels(root / "bad.csv", objects);
      ADD_FAILURE() << "no error for " << text;
    } catch (const ConfigError& e) {
      EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
    }
  };
  expectError("object,label\nm/a.obj,holder\nm/b.obj,x,y\n", "bad.csv:3: expected 2 fields");
  expectError("m/a.obj\n", "bad.csv:1: expected 2 fields");
  expectError("m/a.obj,\n", "bad.csv:1: the label");
  expectError("\"m/a.obj,holder\n", "bad.csv:1: unterminated");
  expectError("m/a.obj,holder\n./m/a.obj,shedder\n", "bad.csv:2:");
  EXPECT_THROW(applyLabels(root / "missing.csv", objects), IoError);

  // Found by tests/fuzz (labels_fuzz; corpus labels/crash_name_too_long.csv): a name longer
  // than NAME_MAX made weakly_canonical throw std::filesystem::filesystem_error. Such a row
  // names no object, like any other path that is not in the list.
  const std::string tooLong(300, 'a');
  writeText(root / "long.csv", "m/a.obj,holder\n" + tooLong + ".obj,x\nm/" + tooLong + "/b,y\n");
  EXPECT_EQ(applyLabels(root / "long.csv", objects), 2u);
  EXPECT_EQ(objects[0].label, "holder");
  auto longObject = expandObjects(tooLong + ".obj", root);
  EXPECT_EQ(applyLabels(root / "long.csv", longObject), 2u);
  EXPECT_EQ(longObject[0].label, "x");
}

TEST(Dataset, ItemsOrderIdsAndSeeds) {
  const DatasetSpec spec = smallSpec();
  const auto items = datasetItems(spec);
  ASSERT_EQ(items.size(), 6u);
  EXPECT_EQ(items[0].id, "00000_box");
  EXPECT_EQ(items[1].id, "00001_box_orbit_090");
  EXPECT_EQ(items[5].id, "00005_tall_a_orbit_090");
  EXPECT_EQ(items[0].seed, items[1].seed);  // variants of one object share the seed
  EXPECT_NE(items[0].seed, items[2].seed);
  // The seed follows the object, not its position: reordering keeps it.
  DatasetSpec reversed = spec;
  std::reverse(reversed.objects.begin(), reversed.objects.end());
  EXPECT_EQ(datasetItems(reversed)[4].seed, items[0].seed);
}

TEST(Dataset, ResumeAfterKillMatchesUninterruptedRun) {
  const fs::path& ref = referenceRun();
  const fs::path dir = kDir / "resumed";
  fs::remove_all(dir);
  const DatasetSpec spec = smallSpec();
  struct Killed {};
  EXPECT_THROW(run(spec, dir, {},
                   [](const ItemRecord&, std::size_t finished, std::size_t) {
                     if (finished == 2) throw Killed{};
                   }),
               Killed);
  const auto items = datasetItems(spec);
  // What a kill -9 can leave: the next item's half temp folder. Also a folder without
  // item.json and one with a torn item.json (neither can come from a run; both must rerun).
  writeText(dir / "tmp" / items[2].id / "signature.sig", "half");
  writeText(dir / "items" / items[3].id / "signature.sig", "stale");
  writeText(dir / "items" / items[4].id / "item.json", "{\"item\": ");
  const DatasetSummary s = run(spec, dir);
  EXPECT_EQ(s.skipped, 2u);
  EXPECT_EQ(s.done, 4u);
  EXPECT_FALSE(fs::exists(dir / "tmp"));
  expectSameDataset(ref, dir);
  // A third run has nothing left to do.
  EXPECT_EQ(run(spec, dir).skipped, 6u);
  EXPECT_EQ(readFile(ref / "index.jsonl"), readFile(dir / "index.jsonl"));
}

TEST(Dataset, MergeOfShardsEqualsUnshardedRun) {
  const fs::path& ref = referenceRun();
  const DatasetSpec spec = smallSpec();
  const fs::path a = kDir / "shard_0", b = kDir / "shard_1", merged = kDir / "merged";
  for (const auto& d : {a, b, merged}) fs::remove_all(d);
  EXPECT_EQ(run(spec, a, {0, 2}).records.size(), 3u);
  // Merging before every shard is there names the missing shard.
  try {
    mergeDatasets({a}, merged);
    ADD_FAILURE() << "merge of one of two shards succeeded";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("1/2"), std::string::npos) << e.what();
  }
  // A shard killed after its first item: the merge lists what is unfinished.
  struct Killed {};
  EXPECT_THROW(run(spec, b, {1, 2},
                   [](const ItemRecord&, std::size_t finished, std::size_t) {
                     if (finished == 1) throw Killed{};
                   }),
               Killed);
  try {
    mergeDatasets({a, b}, merged);
    ADD_FAILURE() << "merge of an unfinished shard succeeded";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("2 items not finished"), std::string::npos) << e.what();
  }
  run(spec, b, {1, 2});
  EXPECT_THROW(mergeDatasets({a, a}, merged), ConfigError);  // same shard twice
  const DatasetSummary m = mergeDatasets({b, a}, merged);
  EXPECT_EQ(m.done, 6u);
  expectSameDataset(ref, merged);
  // The folder of one shard refuses another shard or another dataset.
  EXPECT_THROW(run(spec, a, {1, 2}), ConfigError);
  DatasetSpec other = spec;
  other.seed = 12;
  EXPECT_THROW(run(other, a, {0, 2}), ConfigError);
}

// Regression (faults): two processes on one folder corrupted it. The second one is refused,
// naming the first; merge refuses a shard that is still being written.
TEST(Dataset, AFolderInUseIsRefused) {
  const fs::path dir = kDir / "in_use";
  fs::remove_all(dir);
  fs::create_directories(dir);
  const DatasetSpec spec = smallSpec();
  {
    const FolderLock other(dir, "landscape dataset");
    try {
      run(spec, dir);
      ADD_FAILURE() << "ran in a folder in use";
    } catch (const IoError& e) {
      EXPECT_NE(std::string(e.what()).find("in use by landscape dataset (pid"), std::string::npos)
          << e.what();
    }
    EXPECT_FALSE(fs::exists(dir / "dataset.json"));  // nothing written
  }
  const fs::path& ref = referenceRun();
  {
    const FolderLock writer(ref, "landscape dataset");
    EXPECT_THROW(mergeDatasets({ref}, kDir / "merged_in_use"), ConfigError);
  }
}

TEST(Dataset, MissingAndBrokenObjectsAreFailedItems) {
  const fs::path dir = kDir / "failures";
  fs::remove_all(dir);
  DatasetSpec spec;
  spec.template_scene = templateScene();
  writeText(kDir / "inputs" / "broken" / "bad.obj", "v 0 0 0\nv 1 0 0\nf 1 2 7\n");
  writeText(kDir / "inputs" / "broken" / "nan.obj", "v 0 0 nan\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
  for (const char* o : {"builtin:box", "missing/none.obj", "broken/bad.obj", "broken/nan.obj",
                        "builtin:no_such_family", "builtin:sphere"}) {
    auto e = expandObjects(o, kDir / "inputs");
    spec.objects.insert(spec.objects.end(), e.begin(), e.end());
  }
  const DatasetSummary s = run(spec, dir);
  ASSERT_EQ(s.records.size(), 6u);
  EXPECT_EQ(s.done, 2u);
  EXPECT_EQ(s.failed, 4u);
  EXPECT_EQ(s.records[0].status, "done");
  EXPECT_EQ(s.records[5].status, "done");
  for (std::size_t i = 1; i <= 4; ++i) {
    EXPECT_EQ(s.records[i].status, "failed");
    EXPECT_FALSE(s.records[i].error.empty());
    EXPECT_EQ(s.records[i].error.find('\n'), std::string::npos);
    EXPECT_FALSE(fs::exists(dir / "items" / s.records[i].item));
  }
  EXPECT_NE(s.records[1].error.find("none.obj"), std::string::npos) << s.records[1].error;
  EXPECT_NE(s.records[2].error.find("bad.obj"), std::string::npos) << s.records[2].error;
  EXPECT_NE(s.records[4].error.find("no_such_family"), std::string::npos) << s.records[4].error;
  const std::string index = readFile(dir / "index.jsonl");
  EXPECT_EQ(std::count(index.begin(), index.end(), '\n'), 6);
  EXPECT_NE(index.find("\"status\":\"failed\",\"error\":"), std::string::npos);
  const ShardStatus status = readShardStatus(dir);  // what `dataset status` lists
  EXPECT_EQ(status.done, 2u);
  ASSERT_EQ(status.failures.size(), 4u);
  EXPECT_EQ(status.failures[0].first, s.records[1].item);
  EXPECT_EQ(status.failures[0].second, s.records[1].error);
}

TEST(Dataset, SpecFileWithGlobLabelsAndVariantGenerators) {
  const fs::path root = kDir / "inputs";
  smallSpec();  // writes the meshes and the template
  writeText(root / "labels.csv", "meshes/tall/a.obj,tower\n");
  writeText(root / "spec.json", R"({
  "name": "spec_test", "template": "template.json", "seed": 5, "up": "y",
  "field_mode": "normalized", "labels": "labels.csv",
  "objects": [ "builtin:box", { "object": "builtin:cylinder", "label": "can" },
               { "glob": "meshes/**/*.obj" } ],
  "variants": [ "", { "rotate_deg": [90, 180], "orbit_deg": [45] }, "tilt_x_030+rot_010" ]
})");
  const DatasetSpec spec = loadDatasetSpec(root / "spec.json");
  ASSERT_EQ(spec.objects.size(), 3u);
  EXPECT_EQ(spec.objects[0].label, "box");
  EXPECT_EQ(spec.objects[1].label, "can");
  EXPECT_EQ(spec.objects[2].label, "tower");
  EXPECT_EQ(spec.objects[2].object, "meshes/tall/a.obj");
  ASSERT_EQ(spec.variants.size(), 5u);
  EXPECT_EQ(spec.variants[1].name(), "rot_090");
  EXPECT_EQ(spec.variants[3].name(), "orbit_045");
  EXPECT_EQ(spec.variants[4].rotate_deg, 10);
  EXPECT_EQ(spec.placement.up, UpAxis::Y);
  ASSERT_TRUE(spec.field_mode);
  EXPECT_EQ(*spec.field_mode, landscape::FieldMode::Normalized);
  // The item scene carries the override and a hash that depends on the variant.
  const Scene templ = loadScene(spec.template_scene);
  const Scene a = itemScene(templ, spec, spec.objects[2], spec.variants[0]);
  const Scene b = itemScene(templ, spec, spec.objects[2], spec.variants[1]);
  EXPECT_EQ(a.encoder.field_mode, landscape::FieldMode::Normalized);
  EXPECT_NE(a.hash, b.hash);
  EXPECT_NE(a.hash, templ.hash);

  writeText(root / "bad_spec.json", R"({ "template": "template.json", "objects": ["builtin:box"],
  "variants": ["spin_010"] })");
  EXPECT_THROW(loadDatasetSpec(root / "bad_spec.json"), ConfigError);
  writeText(root / "bad_spec.json", R"({ "template": "template.json", "objects": ["builtin:box"],
  "colour": 1 })");
  EXPECT_THROW(loadDatasetSpec(root / "bad_spec.json"), ConfigError);

  // Found by tests/fuzz (dataset_spec_fuzz; corpus dataset_spec/crash_name_too_long*.json): a
  // name longer than NAME_MAX made std::filesystem throw filesystem_error out of the reader.
  const std::string tooLong(300, 'a');
  writeText(root / "bad_spec.json",
            R"({ "template": ")" + tooLong + R"(", "objects": ["builtin:box"] })");
  EXPECT_THROW(loadDatasetSpec(root / "bad_spec.json"), IoError);
  EXPECT_THROW(loadDatasetSpec(root / (tooLong + ".json")), IoError);
  writeText(root / "long_object.json",
            R"({ "template": "template.json", "objects": [")" + tooLong + R"(.obj"] })");
  const DatasetSpec longSpec = loadDatasetSpec(root / "long_object.json");
  ASSERT_EQ(longSpec.objects.size(), 1u);
  EXPECT_THROW(itemScene(templ, longSpec, longSpec.objects[0], Arrangement{}), IoError);
}

TEST(Dataset, OpeningAnchorAndThinWallWarningsReachTheItems) {
  const fs::path root = kDir / "inputs";
  // A short pour into a half-size cup: a full-size cup fitted to it has 0.01 m walls,
  // under the fluid's 2r = 0.02 m.
  const std::string pour = std::string(IL_SOURCE_DIR) + "/tests/data/scenes/thin_pour.json";
  writeText(root / "pour_spec.json", R"({ "template": ")" + pour + R"(", "anchor": "opening",
  "objects": ["builtin:cup", "builtin:cup_handle?seed=1"] })");
  const DatasetSpec spec = loadDatasetSpec(root / "pour_spec.json");
  EXPECT_EQ(spec.placement.anchor, Anchor::Opening);
  // The mug's cavity lands on the template cup's axis (x = y = 0), not its bounding box.
  const Scene templ = loadScene(spec.template_scene);
  TriangleMesh mug = itemScene(templ, spec, spec.objects[1], {}).object.load();
  const auto cavity = findOpening(mug);
  ASSERT_TRUE(cavity);
  EXPECT_NEAR(cavity->x, 0.0, 0.003);
  EXPECT_NEAR(cavity->y, 0.0, 0.003);
  EXPECT_GT(std::abs(mug.bounds().center().y()), 0.015f);  // the handle's pull

  const fs::path dir = kDir / "thin_walls";
  fs::remove_all(dir);
  std::vector<std::string> warned;
  const DatasetSummary s = run(spec, dir, {}, [&](const ItemRecord& r, std::size_t, std::size_t) {
    warned.insert(warned.end(), r.warnings.begin(), r.warnings.end());
  });
  ASSERT_EQ(s.done, 2u);
  ASSERT_EQ(warned.size(), 2u);
  EXPECT_NE(warned[0].find("thin_pour.json: /drivers/0: the object's wall is thinner"),
            std::string::npos)
      << warned[0];
  const nlohmann::json item =
      nlohmann::json::parse(readFile(dir / "items" / s.records[0].item / "item.json"));
  EXPECT_EQ(item.at("warnings"), nlohmann::json::array({warned[0]}));
  EXPECT_EQ(nlohmann::json::parse(readFile(dir / "dataset.json"))["placement"]["anchor"],
            "opening");

  writeText(root / "bad_spec.json", R"({ "template": ")" + pour + R"(", "objects": ["builtin:cup"],
  "anchor": "centre" })");
  try {
    loadDatasetSpec(root / "bad_spec.json");
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_NE(
        std::string(e.what()).find("bad_spec.json: /anchor is 'centre' (valid: bounds, opening)"),
        std::string::npos)
        << e.what();
  }
}

TEST(Dataset, MergeBinsIsTheAnalysisDefaultAndNotTheIdentity) {
  // Recorded in dataset.json for the analysis; a folder run under another value resumes.
  const fs::path dir = kDir / "merge_bins";
  fs::remove_all(dir);
  DatasetSpec spec = smallSpec();
  ASSERT_EQ(run(spec, dir).done, 6u);
  EXPECT_EQ(readDatasetFolder(dir).merge_bins, 1);
  spec.merge_bins = 4;
  const DatasetSummary again = run(spec, dir);
  EXPECT_EQ(again.skipped, 6u);
  EXPECT_EQ(nlohmann::json::parse(readFile(dir / "dataset.json"))["analysis"]["merge_bins"], 4);
  EXPECT_EQ(readDatasetFolder(dir).merge_bins, 4);
  spec.merge_bins = 3;  // does not divide the template's 16 bins
  try {
    run(spec, kDir / "merge_bins_3");
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("/merge_bins 3 does not divide the 16 bins"),
              std::string::npos)
        << e.what();
  }
  writeText(kDir / "inputs" / "bad_merge.json",
            R"({ "template": "template.json", "objects": ["builtin:box"], "merge_bins": 0 })");
  EXPECT_THROW(loadDatasetSpec(kDir / "inputs" / "bad_merge.json"), ConfigError);
}

}  // namespace
}  // namespace il::scenes
