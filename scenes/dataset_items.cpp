// Running, resuming and merging datasets: the folder layout of docs/dataset_format.md.
#include <algorithm>
#include <chrono>
#include <map>
#include <set>
#include <sstream>

#include <nlohmann/json.hpp>

#include "il/core/atomic_file.h"
#include "il/core/error.h"
#include "il/core/folder_lock.h"
#include "il/core/json.h"
#include "il/core/mesh_io.h"
#include "il/scenes/dataset.h"

namespace il::scenes {
namespace {

namespace fs = std::filesystem;
using Json = nlohmann::ordered_json;
using Clock = std::chrono::steady_clock;

// 2: per-object templates (manifest `templates`, `objects[].template`, index `template`).
constexpr int kFormatVersion = 2;

double secondsSince(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

std::string oneLine(std::string s) {
  std::replace(s.begin(), s.end(), '\n', ' ');
  std::replace(s.begin(), s.end(), '\r', ' ');
  return s;
}

Json indexLine(const ItemRecord& r) {
  Json j{{"item", r.item},    {"ordinal", r.ordinal}, {"object", r.object},
         {"label", r.label},  {"variant", r.variant}, {"template", r.template_name},
         {"status", r.status}};
  if (r.status == "done") {
    j["signature"] = r.signature;
    j["mesh"] = r.mesh;
  } else {
    j["error"] = r.error;
  }
  j["scene_hash"] = r.scene_hash;
  j["seed"] = r.seed;
  return j;
}

Json timingLine(const ItemRecord& r) {
  return Json{{"item", r.item},
              {"status", r.status},
              {"seconds",
               {{"sensors", r.timings.sensors},
                {"capture", r.timings.capture},
                {"encode", r.timings.encode},
                {"write", r.timings.write},
                {"item", r.seconds}}}};
}

/// The template of `object` among `templates` (DatasetSpec::templates() order).
const Scene& templateFor(const DatasetSpec& spec, const std::vector<Scene>& templates,
                         const DatasetObject& object) {
  const fs::path& path = spec.templateOf(object);
  for (const Scene& t : templates) {
    if (t.source == path) return t;
  }
  throw RuntimeFailure("dataset: template " + path.string() + " was not loaded");  // a bug
}

Json manifest(const DatasetSpec& spec, const std::vector<Scene>& templates, std::size_t items,
              const ShardSpec& shard) {
  const Scene& templ = templates.front();
  Json objects = Json::array();
  for (const DatasetObject& o : spec.objects) {
    objects.push_back({{"object", o.object},
                       {"label", o.label},
                       {"template", templateFor(spec, templates, o).name},
                       {"path", o.resolved.string()}});
  }
  // Every template by name (unique: checkTemplatesComparable), the default first; the hash
  // makes an edited template a different dataset, the path is informative only.
  Json templateList = Json::array();
  for (const Scene& t : templates) {
    templateList.push_back({{"name", t.name}, {"hash", t.hash}, {"path", t.source.string()}});
  }
  Json variants = Json::array();
  for (const Arrangement& v : spec.variants) variants.push_back(v.name());
  return Json{
      {"format", "il.dataset"},
      {"format_version", kFormatVersion},
      {"name", spec.name.empty() ? templ.name : spec.name},
      {"template",
       {{"path", spec.template_scene.string()}, {"name", templ.name}, {"hash", templ.hash}}},
      {"templates", templateList},
      {"allow_mixed_settings", spec.allow_mixed_settings},
      {"seed", spec.seed},
      {"placement",
       {{"up", upAxisName(spec.placement.up)},
        {"fit", fitRuleName(spec.placement.fit)},
        {"anchor", anchorName(spec.placement.anchor)},
        {"units", spec.placement.units}}},
      {"field_mode", landscape::fieldModeName(spec.field_mode.value_or(templ.encoder.field_mode))},
      {"objects", objects},
      {"variants", variants},
      {"items", items},
      {"analysis", {{"merge_bins", spec.merge_bins}}},
      {"shard", {{"index", shard.index}, {"count", shard.count}}}};
}

/// What must agree between runs of one dataset: the manifest without the shard and without
/// absolute paths (shards may run on machines with different folders).
Json identity(Json m) {
  m.erase("shard");
  m.erase("analysis");  // how to compare the items, not what they are
  if (m.contains("template")) m["template"].erase("path");
  if (m.contains("templates")) {
    for (auto& t : m["templates"]) t.erase("path");
  }
  if (m.contains("objects")) {
    for (auto& o : m["objects"]) o.erase("path");
  }
  return m;
}

/// The first top-level key whose values differ, for the message.
std::string firstDifference(const Json& a, const Json& b) {
  for (const auto& [key, value] : a.items()) {
    if (!b.contains(key) || b.at(key) != value) return key;
  }
  for (const auto& [key, value] : b.items()) {
    if (!a.contains(key)) return key;
  }
  return "(none)";
}

Json readJson(const fs::path& path) {
  return parseJson<Json>(readFile(path), path.string());
}

void writeJsonLines(const fs::path& path, const std::vector<Json>& lines) {
  std::string text;
  for (const Json& j : lines) text += j.dump() + "\n";
  writeTextAtomically(path, text);
}

/// The record of a finished earlier item, when its item.json is present, parses and
/// matches what this run expects of it (and its files are there).
std::optional<ItemRecord> finishedItem(const fs::path& folder, const ItemRecord& expected) {
  const fs::path file = folder / "item.json";
  std::error_code ec;
  if (!fs::is_regular_file(file, ec)) return std::nullopt;
  try {
    const Json j = parseJson<Json>(readFile(file), file.string());
    ItemRecord r = expected;
    if (j.at("item") != r.item || j.at("ordinal") != r.ordinal || j.at("object") != r.object ||
        j.at("variant") != r.variant || j.at("template") != r.template_name ||
        j.at("seed") != r.seed || j.at("status") != "done") {
      return std::nullopt;
    }
    for (const char* f : {"signature.sig", "signature.sig.json", "object.ply"}) {
      if (!fs::is_regular_file(folder / f, ec)) return std::nullopt;
    }
    r.label = j.at("label").get<std::string>();
    r.status = "done";
    r.signature = j.at("signature").get<std::string>();
    r.mesh = j.at("mesh").get<std::string>();
    r.scene_hash = j.at("scene_hash").get<std::string>();
    r.skipped = true;
    return r;
  } catch (const std::exception&) {
    return std::nullopt;  // torn or foreign: run the item again
  }
}

/// Runs one item into `tmp`, then renames it to `final`. Throws il::Error on failure.
void runItem(const Scene& scene, const DatasetItem& item, ItemRecord& r, const fs::path& tmp,
             const fs::path& final) {
  fs::create_directories(tmp);
  RunOptions options;
  options.output_dir = tmp;
  options.seed = item.seed;
  options.write_visuals = false;
  options.write_preview = true;
  const RunResult result = runScene(scene, options);
  r.timings = result.timings;
  r.warnings = result.warnings;
  // run.json holds timings and the thread count: it would make items/ differ between runs.
  fs::remove(tmp / "run.json");
  const auto start = Clock::now();
  savePly(tmp / "object.ply", scene.object.load());
  r.status = "done";
  r.signature = (fs::path("items") / item.id / "signature.sig").generic_string();
  r.mesh = (fs::path("items") / item.id / "object.ply").generic_string();
  Json j = indexLine(r);
  const auto& t = scene.object.transform;
  j["placement"] = {{"translate", t.translate}, {"rotate_deg", t.rotate_deg}, {"scale", t.scale}};
  j["samples"] = result.samples;
  j["sensors"] = result.signature.stats.sensors;
  if (!r.warnings.empty()) j["warnings"] = r.warnings;
  writeTextAtomically(tmp / "item.json", j.dump(2) + "\n");
  r.timings.write += secondsSince(start);
  std::error_code ec;
  fs::remove_all(final, ec);  // a folder without a valid item.json (edited by hand)
  fs::create_directories(final.parent_path());
  fs::rename(tmp, final);
}

}  // namespace

DatasetSummary runDataset(const DatasetSpec& spec, const DatasetRunOptions& options) {
  const auto runStart = Clock::now();
  const std::string where = spec.source.empty() ? std::string("dataset") : spec.source.string();
  spec.validate(where + ":");
  if (options.output_dir.empty()) throw ConfigError("dataset: no output folder");
  // Every template is loaded and checked before any item runs: an incomparable or broken
  // template would otherwise surface as a dataset the analysis refuses, or as failed items.
  std::vector<Scene> templates;
  for (const fs::path& t : spec.templates()) {
    templates.push_back(loadScene(t, options.drivers));
    templates.back().source = t;  // as templateFor looks it up
  }
  checkTemplatesComparable(spec, templates);
  for (const Scene& t : templates) {
    if (t.encoder.bins % spec.merge_bins != 0) {
      throw ConfigError(where + ": /merge_bins " + std::to_string(spec.merge_bins) +
                        " does not divide the " + std::to_string(t.encoder.bins) +
                        " bins of template " + t.source.string());
    }
  }
  // A variant that cannot move a template's drivers fails every item alike: say so now.
  for (const Scene& templ : templates) {
    for (const Arrangement& v : spec.variants) {
      std::vector<DriverSpec> drivers = templ.drivers;
      orbitDrivers(drivers, v.orbit_deg, 0.0, 0.0,
                   templ.source.string() + " (variant " + v.name() + ")");
    }
  }
  const std::vector<DatasetItem> items = datasetItems(spec);
  const fs::path& dir = options.output_dir;
  fs::create_directories(dir);
  // One writer per folder; the OS releases the lock when this process dies.
  const FolderLock lock(dir, "landscape dataset");

  const Json m = manifest(spec, templates, items.size(), options.shard);
  const fs::path manifestPath = dir / "dataset.json";
  if (fs::exists(manifestPath)) {
    const Json old = readJson(manifestPath);
    if (identity(old) != identity(m)) {
      throw ConfigError(dir.string() + " holds another dataset ('" +
                        firstDifference(identity(old), identity(m)) +
                        "' differs); use a new folder");
    }
    if (old.value("shard", Json()) != m["shard"]) {
      throw ConfigError(dir.string() + " holds shard " + old["shard"].dump() +
                        ", not the shard asked for; use one folder per shard");
    }
  }
  writeTextAtomically(manifestPath, m.dump(2) + "\n");
  // A killed run leaves at most its current item's temp folder; none of it is done.
  std::error_code ec;
  fs::remove_all(dir / "tmp", ec);

  std::map<std::string, Json> oldTimings;
  for (const Json& t : readJsonLinesFile<Json>(dir / "timings.jsonl")) {
    if (t.contains("item")) oldTimings[t["item"].get<std::string>()] = t;
  }

  std::vector<const DatasetItem*> mine;
  for (const DatasetItem& item : items) {
    if (options.shard.takes(item.ordinal)) mine.push_back(&item);
  }
  DatasetSummary summary;
  std::vector<Json> index, timings;
  for (const DatasetItem* item : mine) {
    const DatasetObject& object = spec.objects[item->object_index];
    const Scene& templ = templateFor(spec, templates, object);
    ItemRecord r;
    r.item = item->id;
    r.ordinal = item->ordinal;
    r.object = object.object;
    r.label = object.label;
    r.variant = item->variant.name();
    r.template_name = templ.name;
    r.seed = item->seed;
    const fs::path final = dir / "items" / item->id;
    if (auto done = finishedItem(final, r)) {
      r = *done;
      r.label = object.label;
      ++summary.skipped;
      timings.push_back(oldTimings.count(r.item) ? oldTimings[r.item] : timingLine(r));
    } else {
      const auto start = Clock::now();
      const fs::path tmp = dir / "tmp" / item->id;
      try {
        const Scene scene = itemScene(templ, spec, object, item->variant);
        r.scene_hash = scene.hash;
        runItem(scene, *item, r, tmp, final);
        ++summary.done;
      } catch (const Error& e) {
        r.status = "failed";
        r.error = oneLine(e.what());
        fs::remove_all(tmp, ec);
        ++summary.failed;
      }
      r.seconds = secondsSince(start);
      timings.push_back(timingLine(r));
    }
    index.push_back(indexLine(r));
    writeJsonLines(dir / "index.jsonl", index);
    writeJsonLines(dir / "timings.jsonl", timings);
    summary.records.push_back(r);
    if (options.on_item) options.on_item(r, summary.records.size(), mine.size());
  }
  if (mine.empty()) {
    writeJsonLines(dir / "index.jsonl", {});
    writeJsonLines(dir / "timings.jsonl", {});
  }
  fs::remove_all(dir / "tmp", ec);
  summary.seconds = secondsSince(runStart);
  return summary;
}

DatasetSummary mergeDatasets(const std::vector<fs::path>& shards, const fs::path& output) {
  if (shards.empty()) throw ConfigError("merge: no shard folders given");
  std::vector<Json> manifests;
  for (const fs::path& s : shards) {
    if (!fs::exists(s / "dataset.json")) {
      throw IoError(s.string() + ": not a dataset folder (no dataset.json)");
    }
    if (const auto who = FolderLock::holder(s)) {
      throw ConfigError("merge: " + s.string() + " is still being written by " + *who +
                        "; merge it when that run has finished");
    }
    manifests.push_back(readJson(s / "dataset.json"));
  }
  const Json first = identity(manifests[0]);
  std::size_t count = 0;
  std::map<std::size_t, std::size_t> byIndex;  // shard index -> position in `shards`
  for (std::size_t k = 0; k < shards.size(); ++k) {
    const Json id = identity(manifests[k]);
    if (id != first) {
      throw ConfigError("merge: " + shards[k].string() + " and " + shards[0].string() +
                        " are different datasets ('" + firstDifference(first, id) + "' differs)");
    }
    const Json& sh = manifests[k].at("shard");
    const auto n = sh.at("count").get<std::size_t>(), i = sh.at("index").get<std::size_t>();
    if (k == 0) count = n;
    if (n != count) {
      throw ConfigError("merge: " + shards[k].string() + " is shard " + std::to_string(i) + "/" +
                        std::to_string(n) + " but " + shards[0].string() + " is one of " +
                        std::to_string(count));
    }
    if (!byIndex.emplace(i, k).second) {
      throw ConfigError("merge: " + shards[byIndex[i]].string() + " and " + shards[k].string() +
                        " are both shard " + std::to_string(i) + "/" + std::to_string(n));
    }
  }
  std::string missing;
  for (std::size_t i = 0; i < count; ++i) {
    if (!byIndex.count(i)) {
      missing += (missing.empty() ? "" : ", ") + std::to_string(i) + "/" + std::to_string(count);
    }
  }
  if (!missing.empty()) throw ConfigError("merge: shards missing: " + missing);

  const std::size_t total = first.at("items").get<std::size_t>();
  std::map<std::size_t, std::pair<Json, std::size_t>> lines;  // ordinal -> line, shard
  std::map<std::string, Json> timingByItem;
  for (std::size_t k = 0; k < shards.size(); ++k) {
    const std::size_t index = manifests[k]["shard"]["index"].get<std::size_t>();
    for (const Json& line : readJsonLinesFile<Json>(shards[k] / "index.jsonl")) {
      const auto ordinal = line.at("ordinal").get<std::size_t>();
      if (ordinal % count != index || ordinal >= total) {
        throw ConfigError("merge: " + shards[k].string() + "/index.jsonl holds item " +
                          line.at("item").get<std::string>() + ", not of shard " +
                          std::to_string(index) + "/" + std::to_string(count));
      }
      lines[ordinal] = {line, k};
    }
    for (const Json& t : readJsonLinesFile<Json>(shards[k] / "timings.jsonl")) {
      timingByItem[t.at("item").get<std::string>()] = t;
    }
  }
  std::string lacking;
  std::size_t lackingCount = 0;
  for (std::size_t o = 0; o < total; ++o) {
    if (lines.count(o)) continue;
    if (++lackingCount <= 10) {
      lacking += (lacking.empty() ? "" : ", ") + std::to_string(o) + " (shard " +
                 std::to_string(o % count) + ", " + shards[byIndex[o % count]].string() + ")";
    }
  }
  if (lackingCount > 0) {
    throw ConfigError("merge: " + std::to_string(lackingCount) +
                      " items not finished yet, ordinals " + lacking +
                      (lackingCount > 10 ? ", ..." : "") + "; resume those shards first");
  }
  if (fs::exists(output / "dataset.json")) {
    throw ConfigError("merge: " + output.string() + " already holds a dataset");
  }
  fs::create_directories(output);
  const FolderLock lock(output, "landscape dataset merge");

  DatasetSummary summary;
  std::vector<Json> index, timings;
  std::error_code ec;
  for (const auto& [ordinal, entry] : lines) {
    const Json& line = entry.first;
    const std::string item = line.at("item").get<std::string>();
    if (line.at("status") == "done") {
      const fs::path from = shards[entry.second] / "items" / item;
      if (!fs::exists(from / "item.json")) {
        throw IoError(from.string() + ": listed as done but has no item.json");
      }
      // Copy into tmp/, then rename: an interrupted merge never leaves a half item.
      const fs::path tmp = output / "tmp" / item;
      fs::remove_all(tmp, ec);
      fs::create_directories(tmp.parent_path());
      fs::copy(from, tmp, fs::copy_options::recursive);
      fs::remove_all(output / "items" / item, ec);
      fs::create_directories(output / "items");
      fs::rename(tmp, output / "items" / item);
      ++summary.done;
    } else {
      ++summary.failed;
    }
    ItemRecord r;
    r.item = item;
    r.ordinal = ordinal;
    r.template_name = line.value("template", "");
    r.status = line.at("status").get<std::string>();
    r.error = line.value("error", "");
    summary.records.push_back(r);
    index.push_back(line);
    if (timingByItem.count(item)) timings.push_back(timingByItem[item]);
  }
  Json m = manifests[byIndex[0]];
  m["shard"] = {{"index", 0}, {"count", 1}};
  writeJsonLines(output / "index.jsonl", index);
  writeJsonLines(output / "timings.jsonl", timings);
  writeTextAtomically(output / "dataset.json", m.dump(2) + "\n");
  fs::remove_all(output / "tmp", ec);
  return summary;
}

}  // namespace il::scenes
