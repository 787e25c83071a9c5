#pragma once
/// @file
/// @brief Signature datasets: scene templates run over a collection of objects and their
/// arrangement variants, written as the folder of docs/dataset_format.md; resumable,
/// shardable and mergeable.
///
/// A dataset has one default template; an object may name its own (sit / lie / walk in one
/// dataset). Every item is identified by (object as given, its template, variant). Its seed
/// is `Rng::mix(dataset seed, FNV-1a(object as given))`: variants of one object (and one
/// object under two templates) share the seed so that an experiment compares arrangements or
/// interactions, not random sensor draws, and neither the shard nor the position in the
/// list changes it.

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "il/landscape/signature.h"
#include "il/scenes/object_placement.h"
#include "il/scenes/runner.h"

namespace il::scenes {

/// One object of a collection.
struct DatasetObject {
  /// As given: `builtin:...`, or a path as written (relative to the spec file or, on the
  /// command line, to the working folder). Item identity and seed derive from this string.
  std::string object;
  std::string label;               ///< class label, "" when none
  std::filesystem::path resolved;  ///< absolute file path; empty for builtins
  /// The scene template this object runs (absolute); empty = the dataset's `template_scene`.
  std::filesystem::path template_scene;
};

/// The identity of a dataset: what `dataset.json` records and `merge` compares.
struct DatasetSpec {
  std::string name;
  std::filesystem::path template_scene;  ///< the scene file (absolute)
  std::vector<DatasetObject> objects;
  /// Variants of every object, in this order; empty = each object once, canonically ("").
  std::vector<Arrangement> variants;
  PlacementSettings placement;
  /// Overrides the template's encoder mode (time_variant keeps speed, normalized drops it).
  std::optional<landscape::FieldMode> field_mode;
  std::uint64_t seed = 1;
  /// Run templates whose signatures are not comparable (checkTemplatesComparable) anyway;
  /// the analysis commands then refuse the dataset as a whole.
  bool allow_mixed_settings = false;
  /// The analysis commands' default --merge-bins for this dataset (landscape::mergeBins;
  /// JSON `merge_bins`, >= 1): recorded in dataset.json under `analysis`, outside the
  /// identity a resume checks, so that changing it never refuses a folder.
  int merge_bins = 1;
  std::filesystem::path source;  ///< the spec file, for messages (empty on the command line)

  /// The template `object` runs: its own, else the dataset's.
  const std::filesystem::path& templateOf(const DatasetObject& object) const {
    return object.template_scene.empty() ? template_scene : object.template_scene;
  }
  /// Every template the objects run, the default first (even when no object uses it), then
  /// the others in first-use order.
  std::vector<std::filesystem::path> templates() const;

  /// @throw ConfigError naming the key: no objects, an object listed twice with the same
  ///        template, duplicate variant names, unknown units.
  void validate(const std::string& path) const;
};

/// The settings a scene gives its signatures (those landscape::checkComparable compares),
/// with the dataset's field-mode override applied.
landscape::SignatureSettings signatureSettings(const Scene& scene,
                                               const std::optional<landscape::FieldMode>& mode);

/// @brief Checks that every template of a dataset gives comparable signatures: the same
/// sensor sample distance and depth, encoder settings (resolution, mode after the
/// dataset's override, bins, time spans, scales) and capture step. Template scene names
/// must be distinct (items and the manifest name their template by it).
/// @param templates the loaded templates, in `DatasetSpec::templates()` order.
/// @throw ConfigError, one line naming both template files and the differing scene key
///        with both values, unless `spec.allow_mixed_settings` (names must differ always).
void checkTemplatesComparable(const DatasetSpec& spec, const std::vector<Scene>& templates);

/// @brief Reads a dataset spec file (docs/dataset_format.md, "Spec files"). Paths, globs and
/// a labels file are relative to the spec; `template` (top level, and per object entry)
/// may also be a library scene name.
/// @throw IoError (missing file, bad JSON), ConfigError (schema, naming the JSON path).
DatasetSpec loadDatasetSpec(const std::filesystem::path& path);

/// @brief Files matching a glob, sorted by path (byte order), each as the pattern's literal
/// prefix joined with the matched rest (so relative patterns give relative paths).
///
/// Components are matched with fnmatch(3) (`*`, `?`, `[...]`; a leading dot must be matched
/// explicitly); a component `**` matches zero or more folders (not hidden ones, symlinked
/// folders not followed). Relative patterns are resolved against `base`.
std::vector<std::string> globFiles(const std::string& pattern,
                                   const std::filesystem::path& base = ".");

/// True when `text` holds a glob character (`*`, `?`, `[`) and is not a `builtin:` spec.
bool isGlobPattern(const std::string& text);

/// @brief Expands one `--objects` argument: a `builtin:` spec, a glob, or a plain path (kept
/// even when missing: it becomes a failed item). Labels default to the parent folder's name
/// (the family name for builtins, e.g. `cup_handle` for `builtin:cup_handle?seed=3`).
/// @throw ConfigError when a glob matches no file.
std::vector<DatasetObject> expandObjects(const std::string& argument,
                                         const std::filesystem::path& base = ".");

/// @brief Applies a labels CSV (`object,label`, optional header, `#` comments, double quotes
/// for fields holding commas; paths relative to the CSV). Objects it does not name keep
/// their default label.
/// @return the number of CSV rows that name no object of the list (for a warning).
/// @throw IoError when unreadable; ConfigError `labels.csv:LINE: ...` when a row does not have
///        exactly two fields, a field is empty, a quote is unterminated, or an object is
///        labelled twice differently.
std::size_t applyLabels(const std::filesystem::path& csv, std::vector<DatasetObject>& objects);

/// Part i of n: items whose ordinal % n == i.
struct ShardSpec {
  std::size_t index = 0;
  std::size_t count = 1;
  /// @throw ConfigError naming `where` unless the text is "i/n" with 0 <= i < n.
  static ShardSpec parse(const std::string& text, const std::string& where);
  bool takes(std::size_t ordinal) const { return ordinal % count == index; }
};

/// One item of the full (unsharded) order.
struct DatasetItem {
  std::string id;  ///< folder name: ordinal (5 digits), object and variant, e.g. 00003_cup_rot_090
  std::size_t ordinal = 0;
  std::size_t object_index = 0;
  Arrangement variant;
  std::uint64_t seed = 0;
};

/// The items in order: objects in list order, each object's variants in list order.
std::vector<DatasetItem> datasetItems(const DatasetSpec& spec);

/// @brief The scene item `object` runs: the template with its object replaced and placed
/// (placementTransform), drivers orbited, the field mode overridden, and a hash over the
/// template hash, the object's bytes, the placement and the variant.
/// @throw IoError / DataError / ConfigError when the object cannot be read or placed.
Scene itemScene(const Scene& templ, const DatasetSpec& spec, const DatasetObject& object,
                const Arrangement& variant);

/// @brief Runs single items of a dataset outside its folder, writing nothing: the scene an
/// item runs (itemScene), changed by `change` when given, with `seed` for the run. For
/// settings a dataset does not override (experiments) and for re-runs with another seed
/// (measureStability). Each template is loaded once.
class ItemRunner {
 public:
  ItemRunner(const DatasetSpec& spec, DriverRegistry drivers = {})
      : spec_(spec), drivers_(std::move(drivers)) {}
  /// @throw as loadScene, itemScene and runScene.
  landscape::Signature signature(const DatasetItem& item, std::uint64_t seed,
                                 const std::function<void(Scene&)>& change = {});

 private:
  const DatasetSpec& spec_;
  DriverRegistry drivers_;
  std::map<std::filesystem::path, Scene> templates_;
};

/// What happened to one item; the first fields are the keys of an index.jsonl line.
struct ItemRecord {
  std::string item;
  std::size_t ordinal = 0;
  std::string object, label, variant;
  std::string template_name;  ///< the scene name of the item's template
  std::string status;         ///< "done" or "failed"
  std::string signature, mesh, error, scene_hash;
  std::uint64_t seed = 0;
  /// sceneWarnings() of the item's scene (also in its item.json); empty when skipped.
  std::vector<std::string> warnings;
  RunTimings timings;    ///< zero when skipped or failed early
  double seconds = 0.0;  ///< wall time of the item in this run (0 when skipped)
  bool skipped = false;  ///< done by an earlier run
};

struct DatasetRunOptions {
  std::filesystem::path output_dir;
  ShardSpec shard;
  DriverRegistry drivers;  ///< driver types the templates may name (built-in ones by default)
  /// Called after each item of the shard is recorded (done, failed or skipped), with the
  /// count finished so far and the shard's item count. An exception thrown here stops the
  /// run as a crash would (tests use it to simulate kill -9 after item k).
  std::function<void(const ItemRecord&, std::size_t finished, std::size_t total)> on_item;
};

struct DatasetSummary {
  std::vector<ItemRecord> records;  ///< the shard's items, in item order
  std::size_t done = 0, failed = 0, skipped = 0;
  double seconds = 0.0;  ///< wall time of this run
};

/// @brief Runs (or resumes) a dataset into `options.output_dir` (docs/dataset_format.md).
///
/// Writes dataset.json first; runs each item of the shard into `tmp/<item>/` inside the
/// folder (runScene without visuals, then object.ply, then item.json) and renames the folder
/// to `items/<item>/`; rewrites index.jsonl and timings.jsonl atomically after every item.
/// Items whose item.json is present and valid are skipped; `tmp/` left by a killed run is
/// removed. Every template is loaded and checked (checkTemplatesComparable) before any item. An
/// item whose object is missing or unloadable, or whose run throws il::Error, is recorded as failed
/// with its one-line reason; failed items are retried on resume.
/// @throw ConfigError when the folder holds a different dataset or shard, a template is
///        invalid or the templates are not comparable, or a variant cannot be applied to the
///        template's drivers; IoError when the folder cannot be written.
DatasetSummary runDataset(const DatasetSpec& spec, const DatasetRunOptions& options);

/// @brief Joins shard folders into `output` (a copy; the shards are left as they are).
/// @throw ConfigError when the manifests disagree (naming the key and both folders), shards
///        overlap or are missing (listing them), or a shard lacks items (listing them).
DatasetSummary mergeDatasets(const std::vector<std::filesystem::path>& shards,
                             const std::filesystem::path& output);

}  // namespace il::scenes
