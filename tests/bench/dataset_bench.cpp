// Dataset throughput (objects per minute) for each demonstration dataset at its default
// settings, split into sensors / capture (simulation + tracking) / encode / write, beside
// the reference: the bare template run through runScene with no output. The ratio of the two
// is what the dataset machinery (placement, files, resume bookkeeping) costs.
//
//   build/tests/bench/dataset_bench                     # every demo dataset
//   build/tests/bench/dataset_bench --benchmark_filter=orientation
#include <benchmark/benchmark.h>

#include <algorithm>
#include <filesystem>
#include <string>

#include "il/scenes/dataset.h"

namespace {

namespace fs = std::filesystem;
using namespace il::scenes;

struct Demo {
  const char* name;
  const char* spec;
  std::size_t items;  ///< items per iteration (the first ones of the spec)
};

// Few items for the fluid datasets: one pour is a few seconds, one wind-tunnel run ~6 s.
constexpr Demo kDemos[] = {{"orientation_chair", "orientation_chair.json", 8},
                           {"pour_containers", "pour_containers.json", 2},
                           {"wind_vehicles", "wind_vehicles.json", 1},
                           {"body", "body.json", 4},
                           {"seating", "seating.json", 3}};

fs::path specPath(const Demo& d) {
  // Benchmarks get no source-dir macro; the scene library's folder sits beside datasets/.
  return sceneLibraryDir().parent_path() / "datasets" / d.spec;
}

/// The spec cut to its first `items` items (objects x variants, in item order).
DatasetSpec cutSpec(const Demo& d) {
  DatasetSpec spec = loadDatasetSpec(specPath(d));
  const std::size_t perObject = spec.variants.empty() ? 1 : spec.variants.size();
  if (d.items < perObject) {
    spec.objects.resize(1);
    spec.variants.resize(d.items);
  } else {
    spec.objects.resize(std::min(spec.objects.size(), d.items / perObject));
  }
  return spec;
}

void datasetItems(benchmark::State& state, const Demo& d) {
  const DatasetSpec spec = cutSpec(d);
  const fs::path dir = fs::temp_directory_path() / ("il_dataset_bench_" + std::string(d.name));
  RunTimings sum;
  std::size_t items = 0;
  double seconds = 0;
  for (auto _ : state) {
    fs::remove_all(dir);
    DatasetRunOptions options;
    options.output_dir = dir;
    const DatasetSummary s = runDataset(spec, options);
    for (const ItemRecord& r : s.records) {
      sum.sensors += r.timings.sensors;
      sum.capture += r.timings.capture;
      sum.encode += r.timings.encode;
      sum.write += r.timings.write;
      seconds += r.seconds;
    }
    items += s.done;
    if (s.failed > 0) state.SkipWithError("an item failed");
  }
  fs::remove_all(dir);
  state.SetItemsProcessed(static_cast<std::int64_t>(items));
  const double n = static_cast<double>(std::max<std::size_t>(items, 1));
  state.counters["objects_per_min"] = 60.0 * n / seconds;
  state.counters["sensors_s"] = sum.sensors / n;
  state.counters["capture_s"] = sum.capture / n;
  state.counters["encode_s"] = sum.encode / n;
  state.counters["write_s"] = sum.write / n;
}

/// Reference: the template scene itself, once per item, no files.
void bareRuns(benchmark::State& state, const Demo& d) {
  const DatasetSpec spec = cutSpec(d);
  const Scene scene = loadScene(spec.template_scene);
  const std::size_t perIteration = std::min<std::size_t>(d.items, 2);
  std::size_t runs = 0;
  for (auto _ : state) {
    for (std::size_t k = 0; k < perIteration; ++k) {
      const RunResult r = runScene(scene, RunOptions{});
      benchmark::DoNotOptimize(r.samples);
      ++runs;
    }
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(runs));
}

const bool kRegistered = [] {
  for (const Demo& d : kDemos) {
    benchmark::RegisterBenchmark((std::string("Dataset/") + d.name).c_str(), datasetItems, d)
        ->Iterations(1)
        ->Unit(benchmark::kSecond)
        ->UseRealTime();
    benchmark::RegisterBenchmark((std::string("BareTemplateRun/") + d.name).c_str(), bareRuns, d)
        ->Iterations(1)
        ->Unit(benchmark::kSecond)
        ->UseRealTime();
  }
  return true;
}();

}  // namespace
