#pragma once
/// @file
/// @brief How much of a dataset's signal is seed noise: a sample of its items run again
/// with another seed, each rerun's distance to the item's own signature, against the mean
/// distance between items of one class (`landscape dataset ... --stability K`).

#include <cstddef>
#include <filesystem>
#include <string>
#include <vector>

#include "il/core/progress.h"
#include "il/scenes/dataset.h"
#include "il/scenes/driver_registry.h"

namespace il::scenes {

/// One re-run item.
struct StabilityItem {
  std::string item, label;
  double distance = 0.0;  ///< between the item's signature and its re-run's
};

struct StabilityReport {
  std::vector<StabilityItem> items;
  double mean_seed_distance = 0.0;
  /// Mean distance over pairs of distinct done items of one label (over all pairs when
  /// no label has two items: then `within_class` is false).
  double within_class_mean = 0.0;
  bool within_class = true;
  /// mean_seed_distance / within_class_mean: the share of the class spread that a new
  /// seed alone causes (issue 14 asks for at most 10 %).
  double figure = 0.0;
};

/// @brief Re-runs `sample` done items of the dataset in `dir` (evenly spread over the item
/// order) with seeds derived from their own (Rng::mix(seed, 1)), without writing anything,
/// and compares each re-run with the item's signature.
/// @throw ConfigError for a sample of 0 or larger than the done items; as runScene.
StabilityReport measureStability(const DatasetSpec& spec, const std::filesystem::path& dir,
                                 std::size_t sample, const DriverRegistry& drivers = {},
                                 const ProgressFn& progress = {});

}  // namespace il::scenes
