#pragma once
// Shared by the dataset tests (dataset_test.cpp, dataset_templates_test.cpp,
// dataset_status_test.cpp): a cheap template, a small spec of three objects in two
// arrangements, the reference run of it, and the comparison of two dataset folders.
#include <unistd.h>

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <functional>
#include <string>

#include "il/core/atomic_file.h"
#include "il/scenes/dataset.h"
#include "il/scenes/procedural.h"

namespace il::scenes::dataset_tests {

namespace fs = std::filesystem;
// One folder per process: ctest runs each TEST as its own process, two at a time, and
// tests here rewrite shared inputs and reference runs.
inline const fs::path kDir =
    fs::path(IL_TEST_OUTPUT_DIR) / ("dataset_" + std::to_string(static_cast<long>(::getpid())));

inline void writeText(const fs::path& p, const std::string& text) {
  fs::create_directories(p.parent_path());
  std::ofstream(p, std::ios::binary) << text;
}

inline void writeObj(const fs::path& p, const TriangleMesh& m) {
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
inline fs::path templateScene() {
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
inline DatasetSpec smallSpec() {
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

inline DatasetSummary run(
    const DatasetSpec& spec, const fs::path& dir, ShardSpec shard = {},
    std::function<void(const ItemRecord&, std::size_t, std::size_t)> hook = {}) {
  DatasetRunOptions o;
  o.output_dir = dir;
  o.shard = shard;
  o.on_item = std::move(hook);
  return runDataset(spec, o);
}

/// The uninterrupted, unsharded reference run (computed once).
inline const fs::path& referenceRun() {
  static const fs::path dir = [] {
    const fs::path d = kDir / "reference";
    fs::remove_all(d);
    const DatasetSummary s = run(smallSpec(), d);
    EXPECT_EQ(s.done, 6u);
    return d;
  }();
  return dir;
}

inline void expectSameDataset(const fs::path& a, const fs::path& b) {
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

}  // namespace il::scenes::dataset_tests
