#include "il/scenes/dataset_stability.h"

#include <map>

#include "il/analysis/distance_matrix.h"
#include "il/core/error.h"
#include "il/core/random.h"
#include "il/landscape/signature_io.h"
#include "il/scenes/dataset_folder.h"
#include "il/scenes/runner.h"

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

  StabilityReport r;
  std::map<fs::path, Scene> templates;
  for (std::size_t k = 0; k < sample; ++k) {
    const std::size_t i = k * folder.size() / sample;  // evenly over the item order
    const auto found = byId.find(folder.items[i]);
    if (found == byId.end())
      throw ConfigError("--stability: " + dir.string() + " holds item " + folder.items[i] +
                        ", which the spec does not make");
    const DatasetItem& item = found->second;
    const DatasetObject& object = spec.objects[item.object_index];
    const fs::path& path = spec.templateOf(object);
    if (!templates.count(path)) templates.emplace(path, loadScene(path, drivers));
    RunOptions o;
    o.seed = Rng::mix(item.seed, 1);
    const landscape::Signature again =
        runScene(itemScene(templates.at(path), spec, object, item.variant), o).signature;
    const landscape::Signature own = landscape::readSignature(folder.signatures[i]);
    r.items.push_back({folder.items[i], folder.labels[i], landscape::distance(own, again)});
    r.mean_seed_distance += r.items.back().distance / double(sample);
    report(progress, "stability", double(k + 1) / double(sample));
  }

  const auto d = analysis::signatureDistanceMatrix(readDatasetSignatures(folder));
  double within = 0, all = 0;
  std::size_t withinPairs = 0, allPairs = 0;
  for (std::size_t i = 0; i < folder.size(); ++i) {
    for (std::size_t j = i + 1; j < folder.size(); ++j) {
      all += d(i, j);
      ++allPairs;
      if (!folder.labels[i].empty() && folder.labels[i] == folder.labels[j]) {
        within += d(i, j);
        ++withinPairs;
      }
    }
  }
  r.within_class = withinPairs > 0;
  r.within_class_mean =
      r.within_class ? within / double(withinPairs) : (allPairs ? all / double(allPairs) : 0.0);
  r.figure = r.within_class_mean > 0 ? r.mean_seed_distance / r.within_class_mean : 0.0;
  return r;
}

}  // namespace il::scenes
