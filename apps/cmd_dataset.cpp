// `landscape dataset` and `landscape dataset merge`: signature datasets over object
// collections (docs/dataset_format.md).
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "il/apps/command.h"
#include "il/apps/slurm.h"
#include "il/core/atomic_file.h"
#include "il/core/error.h"
#include "il/scenes/dataset.h"
#include "il/scenes/dataset_stability.h"

namespace il::apps {
namespace {

namespace fs = std::filesystem;

struct DatasetArgs {
  std::string spec, scene, labels, up, fit, units, field_mode, shard = "0/1";
  std::vector<std::string> objects, variants;
  std::string output;
  bool timings = false;
  bool allow_mixed_settings = false;
  std::size_t stability = 0;  ///< items re-run with another seed after the run
  SlurmOptions slurm;
};

/// The `dataset` command line that reproduces `a` (and --seed), for a Slurm task: the same
/// arguments as given, so that item ids and seeds, which derive from the objects as written,
/// are the same as in a local run (the task runs in the submitting folder).
std::vector<std::string> taskCommand(const DatasetArgs& a, const CommonOptions& common) {
  std::vector<std::string> c;
  if (!a.spec.empty()) c.push_back(a.spec);
  const auto flag = [&](const char* name, const std::string& value) {
    if (!value.empty()) c.insert(c.end(), {name, value});
  };
  flag("--scene", a.scene);
  for (const auto& o : a.objects) flag("--objects", o);
  flag("--labels", a.labels);
  for (const auto& v : a.variants) flag("--variants", v);
  flag("--up", a.up);
  flag("--fit", a.fit);
  flag("--units", a.units);
  flag("--field-mode", a.field_mode);
  if (a.allow_mixed_settings) c.push_back("--allow-mixed-settings");
  if (common.seed) flag("--seed", std::to_string(*common.seed));
  if (a.timings) c.push_back("--timings");
  c.push_back("-q");  // the logs hold the summary; progress lines would fill them
  return c;
}

scenes::DatasetSpec specFromArgs(const DatasetArgs& a, const CommonOptions& common) {
  scenes::DatasetSpec spec;
  if (!a.spec.empty()) {
    for (const auto& [given, name] : {std::pair{!a.scene.empty(), "--scene"},
                                      {!a.objects.empty(), "--objects"},
                                      {!a.labels.empty(), "--labels"},
                                      {!a.variants.empty(), "--variants"},
                                      {!a.up.empty(), "--up"},
                                      {!a.fit.empty(), "--fit"},
                                      {!a.units.empty(), "--units"}}) {
      if (given) {
        throw ConfigError(std::string(name) + " is given by the spec file " + a.spec +
                          " (only --shard, --seed, --field-mode and --allow-mixed-settings "
                          "override it)");
      }
    }
    // A library spec by name ("seating"), as `landscape list` shows them, or a file.
    const fs::path library = scenes::datasetLibraryDir() / (a.spec + ".json");
    std::error_code ec;
    const bool byName = !fs::exists(a.spec, ec) && a.spec.find('/') == std::string::npos &&
                        fs::is_regular_file(library, ec);
    spec = scenes::loadDatasetSpec(byName ? library : fs::path(a.spec));
  } else {
    if (a.scene.empty()) throw ConfigError("dataset: give a SPEC.json or --scene");
    if (a.objects.empty()) throw ConfigError("dataset: --objects is required with --scene");
    spec.template_scene = fs::absolute(scenes::resolveScenePath(a.scene));
    for (const std::string& o : a.objects) {
      auto expanded = scenes::expandObjects(o);
      spec.objects.insert(spec.objects.end(), expanded.begin(), expanded.end());
    }
    if (!a.labels.empty()) {
      const std::size_t unused = scenes::applyLabels(a.labels, spec.objects);
      if (unused > 0) {
        std::cerr << "dataset: warning: " << unused << " rows of " << a.labels
                  << " name no object of the collection\n";
      }
    }
    for (const std::string& list : a.variants) {
      std::stringstream ss(list);
      std::string name;
      while (std::getline(ss, name, ',')) {
        spec.variants.push_back(scenes::Arrangement::parse(name, "--variants"));
      }
    }
    if (!a.up.empty()) spec.placement.up = scenes::upAxisFromName(a.up, "--up");
    if (!a.fit.empty()) spec.placement.fit = scenes::fitRuleFromName(a.fit, "--fit");
    if (!a.units.empty()) spec.placement.units = a.units;
  }
  if (common.seed) spec.seed = *common.seed;
  if (a.allow_mixed_settings) spec.allow_mixed_settings = true;
  if (!a.field_mode.empty()) {
    try {
      spec.field_mode = landscape::fieldModeFromName(a.field_mode);
    } catch (const ConfigError& e) {
      throw ConfigError(std::string("--field-mode: ") + e.what());
    }
  }
  spec.validate(a.spec.empty() ? "dataset" : a.spec + ":");
  return spec;
}

void printTimings(const scenes::DatasetSummary& summary) {
  scenes::RunTimings sum;
  double items = 0;
  std::size_t ran = 0;
  for (const auto& r : summary.records) {
    if (r.skipped || r.status != "done") continue;
    sum.sensors += r.timings.sensors;
    sum.capture += r.timings.capture;
    sum.encode += r.timings.encode;
    sum.write += r.timings.write;
    items += r.seconds;
    ++ran;
  }
  if (ran == 0) {
    std::cout << "timings: no item ran in this call\n";
    return;
  }
  const double n = static_cast<double>(ran);
  std::printf(
      "timings over %zu items: %.2f objects/min; per item %.3f s = sensors %.3f s, capture "
      "(simulation + tracking) %.3f s, encode %.3f s, write %.3f s, other %.3f s\n",
      ran, 60.0 * n / items, items / n, sum.sensors / n, sum.capture / n, sum.encode / n,
      sum.write / n, (items - sum.sensors - sum.capture - sum.encode - sum.write) / n);
}

/// `--stability K`: the seed-to-seed distance of K re-run items against the class spread;
/// DS/stability.json holds the figures (apart from index.jsonl: it is a measurement).
void printStability(const scenes::DatasetSpec& spec, const DatasetArgs& args,
                    const CommonOptions& common) {
  const scenes::StabilityReport r = scenes::measureStability(
      spec, args.output, args.stability, common.drivers, makeProgressPrinter(common.quiet));
  nlohmann::ordered_json j;
  j["format"] = "il.dataset_stability";
  j["version"] = 1;
  j["mean_seed_distance"] = r.mean_seed_distance;
  j[r.within_class ? "within_class_mean" : "mean_item_distance"] = r.within_class_mean;
  j["figure"] = r.figure;
  for (const auto& item : r.items)
    j["items"].push_back({{"item", item.item}, {"label", item.label}, {"distance", item.distance}});
  writeTextAtomically(fs::path(args.output) / "stability.json", j.dump(2) + "\n");
  double largest = 0;
  for (const auto& item : r.items) largest = std::max(largest, item.distance);
  std::printf(
      "stability: %zu items re-run with another seed: mean distance to themselves %.4g, "
      "%.1f %% of the mean %s distance %.4g (largest %.1f %%); wrote %s\n",
      r.items.size(), r.mean_seed_distance, 100.0 * r.figure,
      r.within_class ? "within-class" : "item-to-item (no class has two items)",
      r.within_class_mean, r.within_class_mean > 0 ? 100.0 * largest / r.within_class_mean : 0.0,
      (fs::path(args.output) / "stability.json").string().c_str());
}

void runDatasetCommand(const DatasetArgs& args, const CommonOptions& common) {
  if (args.output.empty()) throw ConfigError("dataset: -o/--output is required");
  const scenes::DatasetSpec spec = specFromArgs(args, common);
  const std::size_t items = scenes::datasetItems(spec).size();
  if (args.stability > items) {
    throw ConfigError("--stability " + std::to_string(args.stability) + ": the dataset has " +
                      std::to_string(items) + " items");
  }
  if (args.slurm.tasks > 0) {
    if (args.shard != "0/1") throw ConfigError("--slurm makes the shards itself; drop --shard");
    if (args.stability > 0)
      throw ConfigError("--stability runs after a local run; run it once the cluster has merged");
    // Custom driver types come along: the tasks run this very binary. --threads gives way
    // to --cpus-per-task.
    submitDatasetToSlurm(args.output, taskCommand(args, common), items, args.slurm);
    return;
  }
  scenes::DatasetRunOptions options;
  options.output_dir = args.output;
  options.shard = scenes::ShardSpec::parse(args.shard, "--shard");
  options.drivers = common.drivers;
  double ranSeconds = 0.0;
  std::size_t ran = 0;
  if (!common.quiet) {
    options.on_item = [&](const scenes::ItemRecord& r, std::size_t done, std::size_t total) {
      std::string eta;
      if (!r.skipped) {
        ranSeconds += r.seconds;
        ++ran;
      }
      if (ran > 0 && done < total) {
        eta = ", ETA " + formatSeconds(ranSeconds / static_cast<double>(ran) *
                                       static_cast<double>(total - done));
      }
      std::cerr << "dataset: item " << done << "/" << total << " " << r.item << " "
                << (r.skipped ? "done earlier" : r.status)
                << (r.skipped ? "" : " in " + formatSeconds(r.seconds)) << eta << "\n";
      if (r.status == "failed") std::cerr << "  reason: " << r.error << "\n";
      for (const std::string& w : r.warnings) std::cerr << "  warning: " << w << "\n";
    };
  } else {
    options.on_item = [](const scenes::ItemRecord& r, std::size_t, std::size_t) {
      for (const std::string& w : r.warnings)
        std::cerr << "dataset: " << r.item << ": warning: " << w << "\n";
    };
  }
  const scenes::DatasetSummary summary = scenes::runDataset(spec, options);
  std::cout << "dataset " << args.output << ": " << summary.records.size() << " items in shard "
            << options.shard.index << "/" << options.shard.count << ": " << summary.done
            << " done, " << summary.skipped << " done earlier, " << summary.failed << " failed ("
            << formatSeconds(summary.seconds) << ")\n";
  for (const auto& r : summary.records) {
    if (r.status == "failed") std::cout << "  failed " << r.item << ": " << r.error << "\n";
  }
  if (args.timings) printTimings(summary);
  if (!summary.records.empty() && summary.failed == summary.records.size()) {
    throw RuntimeFailure("dataset: every item failed (" + std::to_string(summary.failed) + ")");
  }
  if (args.stability > 0) printStability(spec, args, common);
}

struct MergeArgs {
  std::vector<std::string> shards;
  std::string output;
};

void mergeCommand(const MergeArgs& args) {
  std::vector<fs::path> shards(args.shards.begin(), args.shards.end());
  const scenes::DatasetSummary s = scenes::mergeDatasets(shards, args.output);
  std::cout << "merged " << shards.size() << " shards into " << args.output << ": "
            << s.records.size() << " items (" << s.done << " done, " << s.failed << " failed)\n";
}

}  // namespace

void registerDatasetCommands(CommandSet& commands) {
  auto a = std::make_shared<DatasetArgs>();
  CLI::App* ds = commands.add(
      "dataset",
      "Run scene templates over a collection of objects (and arrangement variants) into a "
      "dataset folder; resumable, shardable",
      [a, &commands] { runDatasetCommand(*a, commands.common()); });
  ds->add_option("spec", a->spec,
                 "Dataset spec file (template, objects, labels, variants), or the name of a "
                 "library spec (`landscape list`)");
  ds->add_option("--scene", a->scene, "Template scene file or library scene name");
  ds->add_option("--objects", a->objects,
                 "Objects: globs ('meshes/**/*.obj'), files or builtin:<name>; several may "
                 "follow one --objects (an unquoted shell glob works too), and it repeats")
      ->allow_extra_args(true);
  ds->add_option("--labels", a->labels, "CSV object,label (paths relative to the CSV)");
  ds->add_option("--variants", a->variants,
                 "Arrangement variants, comma-separated: rot_090, tilt_x_030, tilt_y_030, "
                 "orbit_045, combined with '+'")
      ->allow_extra_args(false);
  ds->add_option("--up", a->up, "Up axis of the object files: x, y or z (default z)");
  ds->add_option("--fit", a->fit, "Scale rule: largest_extent (default), height or none");
  ds->add_option("--units", a->units, "Units of the object files: m (default), cm, mm, in, ft");
  ds->add_option("--field-mode", a->field_mode,
                 "Override the template's encoder mode: time_variant or normalized");
  ds->add_option("--shard", a->shard, "Run part i of n (items with ordinal % n == i), e.g. 0/4");
  ds->add_option("-o,--output", a->output, "Dataset folder (created; resumed when it exists)");
  ds->add_flag("--allow-mixed-settings", a->allow_mixed_settings,
               "Run templates whose signatures are not comparable (different sensors, encoder "
               "or capture step) anyway");
  ds->add_option("--stability", a->stability,
                 "Then re-run K items with another seed and report their distance to "
                 "themselves against the within-class distance (stability.json)")
      ->check(CLI::Range(1, 1000000));
  ds->add_flag("--timings", a->timings,
               "Print objects per minute and the per-stage split of the items run");

  ds->add_option("--slurm", a->slurm.tasks,
                 "Submit to Slurm as a job array of N shards plus a merge job (docs/cluster.md)")
      ->check(CLI::Range(1, 100000));
  ds->add_option("--cpus-per-task", a->slurm.cpus_per_task, "--slurm: CPUs (threads) per task")
      ->capture_default_str()
      ->check(CLI::Range(1, 1024));
  ds->add_option("--time", a->slurm.time, "--slurm: time limit per task, e.g. 02:00:00");
  ds->add_option("--partition", a->slurm.partition, "--slurm: partition");
  ds->add_option("--max-resubmits", a->slurm.max_resubmits,
                 "--slurm: rounds of resubmitting shards a task left unfinished")
      ->capture_default_str()
      ->check(CLI::Range(0, 100));
  ds->add_option("--sbatch", a->slurm.sbatch_args,
                 "--slurm: a further sbatch option, e.g. --sbatch=--account=lab (repeats)")
      ->allow_extra_args(false);

  auto st = std::make_shared<std::vector<std::string>>();
  CLI::App* status =
      commands.add(ds, "status", "Items done, failed and remaining per shard, and the time left",
                   [st] { printDatasetStatus(std::vector<fs::path>(st->begin(), st->end())); });
  status->add_option("folders", *st, "Dataset folders (a --slurm dataset, or shard folders)")
      ->required();
  auto fin = std::make_shared<std::string>();
  CLI::App* finish = commands.add(
      ds, "finish",
      "Merge a --slurm dataset's shards, or resubmit unfinished ones (what its finish job runs)",
      [fin] { finishSlurmDataset(*fin); });
  finish->add_option("dataset", *fin, "The folder given to --slurm as -o")->required();

  auto m = std::make_shared<MergeArgs>();
  CLI::App* merge =
      commands.add(ds, "merge", "Join the shard folders of one dataset", [m] { mergeCommand(*m); });
  merge->add_option("shards", m->shards, "Shard folders")->required();
  merge->add_option("-o,--output", m->output, "Merged dataset folder")->required();
}

}  // namespace il::apps
