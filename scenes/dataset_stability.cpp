#include "il/scenes/dataset_stability.h"

#include <cmath>
#include <map>

#include "il/analysis/distance_matrix.h"
#include "il/analysis/embedding.h"
#include "il/core/error.h"
#include "il/core/random.h"
#include "il/scenes/dataset_folder.h"

namespace il::scenes {

namespace fs = std::filesystem;

StabilityReport measureStability(const DatasetSpec& spec, const fs::path& dir, std::size_t sample,
                                 const DriverRegistry& drivers, const ProgressFn& progress) {
  const DatasetFolder folder = readDatasetFolder(dir);
  if (sample == 0 || sample > folder.size())
    throw ConfigError("--stability: the sample must be 1 to " + std::to_string(folder.size()) +
                      " (the done items), got " + std::to_string(sample));
  std::map<std::string, DatasetItem> byId;
  for (const DatasetItem& item : datasetItems(spec)) byId.emplace(item.id, item);

  const auto own = readDatasetSignatures(folder);
  StabilityReport r;
  ItemRunner runner(spec, drivers);
  for (std::size_t k = 0; k < sample; ++k) {
    const std::size_t i = k * folder.size() / sample;  // evenly over the item order
    const auto found = byId.find(folder.items[i]);
    if (found == byId.end())
      throw ConfigError("--stability: " + dir.string() + " holds item " + folder.items[i] +
                        ", which the spec does not make");
    const landscape::Signature again =
        runner.signature(found->second, Rng::mix(found->second.seed, 1));
    r.items.push_back({folder.items[i], folder.labels[i], landscape::distance(own[i], again)});
    r.mean_seed_distance += r.items.back().distance / double(sample);
    report(progress, "stability", double(k + 1) / double(sample));
  }

  // The class spread: the mean over same-label pairs (classDistanceRatios' overall internal
  // mean), or over all pairs when no label has two items.
  const auto d = analysis::signatureDistanceMatrix(own);
  const double within = analysis::classDistanceRatios(d, folder.labels).overall.internal_mean;
  r.within_class = std::isfinite(within);
  if (r.within_class) {
    r.within_class_mean = within;
  } else {
    double all = 0;
    for (std::size_t i = 0; i < folder.size(); ++i)
      for (std::size_t j = i + 1; j < folder.size(); ++j) all += d(i, j);
    const std::size_t pairs = folder.size() * (folder.size() - 1) / 2;
    r.within_class_mean = pairs ? all / double(pairs) : 0.0;
  }
  r.figure = r.within_class_mean > 0 ? r.mean_seed_distance / r.within_class_mean : 0.0;
  return r;
}

}  // namespace il::scenes
