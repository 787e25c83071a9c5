// Dataset runs: globs, labels, resume after a kill, shards and merge, failed items.
#include "il/scenes/dataset.h"

#include <unistd.h>

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "il/core/atomic_file.h"
#include "il/core/error.h"
#include "il/core/folder_lock.h"
#include "il/scenes/dataset_stability.h"
#include "il/scenes/dataset_status.h"
#include "il/scenes/procedural.h"

namespace il::scenes {
namespace {

namespace fs = std::filesystem;
// One folder per process: ctest runs each TEST as its own process, two at a time, and
// tests here rewrite shared inputs and reference runs.
const fs::path kDir =
    fs::path(IL_TEST_OUTPUT_DIR) / ("dataset_" + std::to_string(static_cast<long>(::getpid())));

void writeText(const fs::path& p, const std::string& text) {
  fs::create_directories(p.parent_path());
  std::ofstream(p, std::ios::binary) << text;
}

void writeObj(const fs::path& p, const TriangleMesh& m) {
  std::string s;
  for (const Vec3f& v : m.vertices) {
    s += "v " + std::to_string(v.x()) + " " + std::to_string(v.y()) + " " + std::to_string(v.z()) +
         "\n";
  }
  for (const auto& t : m.triangles) {
    s += "f " + std::to_string(t[0] + 1) + " " + std::to_string(t[1] + 1) + " " +
         std::to_string(t[2] + 1) + "\n";
  }
  writeText(p, s);
}

/// A cheap template: a ball (300 motion particles) sweeping over a 0.5 m box for 0.5 s.
fs::path templateScene() {
  const fs::path p = kDir / "inputs" / "template.json";
  writeText(p, R"({
  "name": "dataset_test", "seed": 3,
  "object": { "mesh": "builtin:box" },
  "interaction_space": { "margin": 0.4 },
  "drivers": [ { "type": "rigid", "mesh": "builtin:sphere", "particle_count": 300,
    "keyframes": [ { "time_seconds": 0.0, "translate": [0.8, 0.1, 0.4] },
                   { "time_seconds": 0.5, "translate": [-0.8, -0.1, 0.45], "rotate_deg": [0, 0, 90] } ] } ],
  "capture": { "dt_seconds": 0.025, "duration_seconds": 0.5 },
  "landscape": { "sensors": { "sample_distance": 0.08, "max_depth": 6 } }
})");
  return p;
}

/// Three objects (two builtins and a y-up file), each canonically and orbited: 6 items.
DatasetSpec smallSpec() {
  DatasetSpec spec;
  spec.template_scene = templateScene();
  spec.seed = 11;
  writeObj(kDir / "inputs" / "meshes" / "tall" / "a.obj",
           makeBox(Vec3f(0.2f, 0.9f, 0.3f), Vec3f(3.f, 0.45f, -1.f)));
  for (const char* o : {"builtin:box", "builtin:cylinder"}) {
    auto e = expandObjects(o);
    spec.objects.insert(spec.objects.end(), e.begin(), e.end());
  }
  auto files = expandObjects("meshes/**/*.obj", kDir / "inputs");
  spec.objects.insert(spec.objects.end(), files.begin(), files.end());
  spec.placement.up = UpAxis::Y;  // builtins are symmetric enough; the file is y-up
  spec.variants = {Arrangement::parse("", "t"), Arrangement::parse("orbit_090", "t")};
  return spec;
}

DatasetSummary run(const DatasetSpec& spec, const fs::path& dir, ShardSpec shard = {},
                   std::function<void(const ItemRecord&, std::size_t, std::size_t)> hook = {}) {
  DatasetRunOptions o;
  o.output_dir = dir;
  o.shard = shard;
  o.on_item = std::move(hook);
  return runDataset(spec, o);
}

/// The uninterrupted, unsharded reference run (computed once).
const fs::path& referenceRun() {
  static const fs::path dir = [] {
    const fs::path d = kDir / "reference";
    fs::remove_all(d);
    const DatasetSummary s = run(smallSpec(), d);
    EXPECT_EQ(s.done, 6u);
    return d;
  }();
  return dir;
}

void expectSameDataset(const fs::path& a, const fs::path& b) {
  EXPECT_EQ(readFile(a / "index.jsonl"), readFile(b / "index.jsonl"));
  EXPECT_EQ(readFile(a / "dataset.json"), readFile(b / "dataset.json"));
  std::size_t items = 0;
  for (const auto& e : fs::directory_iterator(a / "items")) {
    const fs::path other = b / "items" / e.path().filename();
    for (const char* f :
         {"signature.sig", "signature.sig.json", "object.ply", "preview.png", "item.json"}) {
      ASSERT_TRUE(fs::exists(other / f)) << other / f;
      EXPECT_EQ(readFile(e.path() / f), readFile(other / f)) << e.path().filename() << "/" << f;
    }
    ++items;
  }
  EXPECT_EQ(items, 6u);
}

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

TEST(DatasetStatus, CountsWhatAShardHoldsWhileItRuns) {
  EXPECT_EQ(shardItemCount(6, 0, 4), 2u);  // ordinals 0, 4
  EXPECT_EQ(shardItemCount(6, 3, 4), 1u);  // 3
  EXPECT_EQ(shardItemCount(2, 3, 4), 0u);
  EXPECT_EQ(shardItemCount(7, 0, 1), 7u);
  const DatasetSpec spec = smallSpec();
  const fs::path dir = kDir / "status";
  fs::remove_all(dir);
  // Not started: every item of the shard remains.
  const ShardStatus before = readShardStatus(dir, 1, 2, 6);
  EXPECT_EQ(before.expected, 3u);
  EXPECT_EQ(before.remaining(), 3u);
  EXPECT_FALSE(before.writer);
  EXPECT_THROW(readShardStatus(dir), IoError);  // no dataset.json to describe it
  // Killed after one item of shard 1/2: one done and timed, two remaining.
  struct Killed {};
  EXPECT_THROW(run(spec, dir, ShardSpec{1, 2},
                   [](const ItemRecord&, std::size_t finished, std::size_t) {
                     if (finished == 1) throw Killed{};
                   }),
               Killed);
  ShardStatus mid = readShardStatus(dir);
  EXPECT_EQ(mid.index, 1u);
  EXPECT_EQ(mid.count, 2u);
  EXPECT_EQ(mid.done, 1u);
  EXPECT_EQ(mid.remaining(), 2u);
  EXPECT_EQ(mid.items_timed, 1u);
  EXPECT_GT(meanItemSeconds({mid}), 0.0);
  EXPECT_THROW(readShardStatus(dir, 0, 2, 6), ConfigError);  // it is shard 1, not 0
  EXPECT_THROW(readShardStatus(dir, 1, 2, 7), ConfigError);  // of 6 items, not 7
  {
    const FolderLock lock(dir, "test writer");
    ASSERT_TRUE(readShardStatus(dir).writer);
    EXPECT_NE(readShardStatus(dir).writer->find("test writer"), std::string::npos);
  }
  run(spec, dir, ShardSpec{1, 2});
  EXPECT_TRUE(readShardStatus(dir).complete());
  EXPECT_EQ(readShardStatus(dir).done, 3u);
}

TEST(DatasetStability, ReRunsASampleWithAnotherSeed) {
  const fs::path& ref = referenceRun();
  const DatasetSpec spec = smallSpec();
  const StabilityReport r = measureStability(spec, ref, 3);
  ASSERT_EQ(r.items.size(), 3u);
  EXPECT_EQ(r.items[0].item, datasetItems(spec)[0].id);  // evenly: items 0, 2, 4
  EXPECT_EQ(r.items[1].item, datasetItems(spec)[2].id);
  for (const auto& item : r.items) EXPECT_GT(item.distance, 0.0) << item.item;  // a new seed
  EXPECT_GT(r.within_class_mean, 0.0);
  EXPECT_NEAR(r.figure, r.mean_seed_distance / r.within_class_mean, 1e-12);
  EXPECT_EQ(measureStability(spec, ref, 3).figure, r.figure);  // deterministic
  EXPECT_THROW(measureStability(spec, ref, 0), ConfigError);
  EXPECT_THROW(measureStability(spec, ref, 7), ConfigError);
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
