#include "il/analysis/weight_fitting.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <map>
#include <numeric>
#include <sstream>

#include <nlohmann/json.hpp>

#include "il/analysis/retrieval.h"
#include "il/core/atomic_file.h"
#include "il/core/error.h"
#include "il/core/json.h"
#include "il/core/random.h"

namespace il::analysis {
namespace {

/// mAP of `labels` over the submatrix of `rows`; 0 when nothing can be evaluated.
double splitMap(const DistanceMatrix& d, std::span<const std::string> labels,
                std::span<const std::size_t> rows) {
  std::vector<std::string> sub;
  for (std::size_t i : rows) sub.push_back(labels[i]);
  const RetrievalEvaluation r = evaluateRetrieval(d.subset(rows), sub);
  return std::isnan(r.map) ? 0.0 : r.map;
}

landscape::AttributeWeights normalised(landscape::AttributeWeights w) {
  double sum = 0.0;
  for (double v : w.w) sum += v;
  for (double& v : w.w) v *= landscape::kAttributeCount / sum;
  return w;
}

struct SearchResult {
  landscape::AttributeWeights weights;
  double initial_score = 0.0, score = 0.0;
  int rounds = 0;
};

/// The coordinate search of the file comment, maximising `score` from options.initial.
SearchResult coordinateSearch(
    const std::function<double(const landscape::AttributeWeights&)>& score,
    const WeightFitOptions& options) {
  SearchResult r;
  landscape::AttributeWeights current = options.initial;
  double currentScore = score(current);
  r.initial_score = currentScore;
  for (r.rounds = 1; r.rounds <= options.max_rounds; ++r.rounds) {
    bool changed = false;
    for (int a = 0; a < landscape::kAttributeCount; ++a) {
      std::vector<double> candidates;
      if (current.w[a] == 0.0) {
        candidates = options.restart_values;
      } else {
        for (double f : options.factors) candidates.push_back(current.w[a] * f);
      }
      landscape::AttributeWeights best = current;
      double bestScore = currentScore;
      for (double value : candidates) {
        landscape::AttributeWeights w = current;
        w.w[a] = value;
        double sum = 0.0;
        for (double v : w.w) sum += v;
        if (sum <= 0.0) continue;  // all weights zero is no distance
        const double m = score(w);
        if (m > bestScore + options.min_gain) {
          bestScore = m;
          best = w;
        }
      }
      if (bestScore > currentScore) {
        current = best;
        currentScore = bestScore;
        changed = true;
      }
    }
    if (!changed) break;
  }
  r.rounds = std::min(r.rounds, options.max_rounds);
  r.weights = current;
  r.score = currentScore;
  return r;
}

/// Leave-one-out mAP of a whole dataset under `w`.
double datasetMap(const LabelledAttributeMatrices& d, const landscape::AttributeWeights& w) {
  std::vector<std::size_t> all(d.labels.size());
  std::iota(all.begin(), all.end(), 0);
  return splitMap(combineAttributeMatrices(d.per_attribute, w), d.labels, all);
}

}  // namespace

void WeightFitOptions::validate(const std::string& path) const {
  if (!(train_fraction > 0.0 && train_fraction < 1.0)) {
    throw ConfigError(path + "/train_fraction must be in (0, 1), got " +
                      std::to_string(train_fraction));
  }
  initial.validate(path + "/initial");
  for (double f : factors) {
    if (!std::isfinite(f) || f < 0.0 || f == 1.0) {
      throw ConfigError(path + "/factors: " + std::to_string(f) + " must be finite, >= 0 and != 1");
    }
  }
  for (double v : restart_values) {
    if (!std::isfinite(v) || v <= 0.0) {
      throw ConfigError(path + "/restart_values: " + std::to_string(v) + " must be > 0");
    }
  }
  if (max_rounds < 1) {
    throw ConfigError(path + "/max_rounds must be >= 1, got " + std::to_string(max_rounds));
  }
  if (!(min_gain >= 0.0)) {
    throw ConfigError(path + "/min_gain must be >= 0, got " + std::to_string(min_gain));
  }
}

TrainTestSplit splitByClass(std::span<const std::string> labels, double trainFraction,
                            std::uint64_t seed) {
  if (!(trainFraction > 0.0 && trainFraction < 1.0)) {
    throw ConfigError("train fraction must be in (0, 1), got " + std::to_string(trainFraction));
  }
  std::map<std::string, std::vector<std::size_t>> members;
  for (std::size_t i = 0; i < labels.size(); ++i) {
    if (!labels[i].empty()) members[labels[i]].push_back(i);
  }
  TrainTestSplit split;
  std::uint64_t ordinal = 0;
  for (auto& [label, items] : members) {
    Rng rng(Rng::mix(seed, ordinal++));
    // Fisher-Yates by hand: std::shuffle's use of the engine is implementation defined.
    for (std::size_t i = items.size(); i > 1; --i) {
      std::swap(items[i - 1], items[rng.below(i)]);
    }
    const std::size_t n = items.size();
    std::size_t train = static_cast<std::size_t>(std::llround(trainFraction * n));
    train = std::max<std::size_t>(1, train);
    if (n >= 2) train = std::min(train, n - 1);
    split.train.insert(split.train.end(), items.begin(), items.begin() + train);
    split.test.insert(split.test.end(), items.begin() + train, items.end());
  }
  std::sort(split.train.begin(), split.train.end());
  std::sort(split.test.begin(), split.test.end());
  return split;
}

WeightFitResult fitWeights(
    const std::array<DistanceMatrix, landscape::kAttributeCount>& perAttribute,
    std::span<const std::string> labels, const WeightFitOptions& options) {
  options.validate();
  if (labels.size() != perAttribute[0].size()) {
    throw DataError("fit weights: " + std::to_string(labels.size()) + " labels for " +
                    std::to_string(perAttribute[0].size()) + " items");
  }
  requireLabelledClasses(labels, "fit weights");
  WeightFitResult r;
  r.initial = options.initial;
  r.split = splitByClass(labels, options.train_fraction, options.seed);
  {
    std::map<std::string, int> trainCount;
    bool usable = false;
    for (std::size_t i : r.split.train) usable |= ++trainCount[labels[i]] >= 2;
    if (!usable) {
      throw DataError(
          "fit weights: the training split has no class with two items; "
          "add items or raise the train fraction");
    }
  }
  // Distances over the training items only: the held-out items never influence the fit.
  std::array<DistanceMatrix, landscape::kAttributeCount> train;
  for (int a = 0; a < landscape::kAttributeCount; ++a)
    train[a] = perAttribute[a].subset(r.split.train);
  std::vector<std::string> trainLabels;
  for (std::size_t i : r.split.train) trainLabels.push_back(labels[i]);
  std::vector<std::size_t> all(r.split.train.size());
  std::iota(all.begin(), all.end(), 0);
  auto trainMap = [&](const landscape::AttributeWeights& w) {
    ++r.evaluations;
    return splitMap(combineAttributeMatrices(train, w), trainLabels, all);
  };

  const SearchResult found = coordinateSearch(trainMap, options);
  r.train_map_initial = found.initial_score;
  r.rounds = found.rounds;
  r.weights = normalised(found.weights);
  r.train_map = found.score;
  if (!r.split.test.empty()) {
    r.test_map_initial =
        splitMap(combineAttributeMatrices(perAttribute, r.initial), labels, r.split.test);
    r.test_map = splitMap(combineAttributeMatrices(perAttribute, r.weights), labels, r.split.test);
  }
  return r;
}

JointWeightFit fitWeightsJointly(std::span<const LabelledAttributeMatrices> datasets,
                                 const WeightFitOptions& options) {
  options.validate();
  if (datasets.empty()) throw DataError("fit weights jointly: no datasets");
  for (const LabelledAttributeMatrices& d : datasets) {
    if (d.labels.size() != d.per_attribute[0].size()) {
      throw DataError("fit weights jointly: " + std::to_string(d.labels.size()) + " labels for " +
                      std::to_string(d.per_attribute[0].size()) + " items");
    }
    requireLabelledClasses(d.labels, "fit weights jointly");
  }
  JointWeightFit r;
  const auto meanMap = [&](const landscape::AttributeWeights& w) {
    ++r.evaluations;
    double sum = 0.0;
    for (const LabelledAttributeMatrices& d : datasets) sum += datasetMap(d, w);
    return sum / double(datasets.size());
  };
  const SearchResult found = coordinateSearch(meanMap, options);
  r.weights = normalised(found.weights);
  r.initial = options.initial;
  r.mean_map_initial = found.initial_score;
  r.mean_map = found.score;
  r.rounds = found.rounds;
  for (const LabelledAttributeMatrices& d : datasets) {
    r.maps_initial.push_back(datasetMap(d, r.initial));
    r.maps.push_back(datasetMap(d, r.weights));
  }
  return r;
}

landscape::AttributeWeights parseWeightSpec(const std::string& text, const std::string& option,
                                            landscape::AttributeWeights base) {
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) {
    const auto eq = item.find('=');
    if (eq == std::string::npos) throw ConfigError(option + ": '" + item + "' is not name=value");
    landscape::Attribute a;
    try {
      a = landscape::attributeFromName(item.substr(0, eq));
    } catch (const ConfigError& e) {
      throw ConfigError(option + ": " + e.what());
    }
    try {
      std::size_t used = 0;
      const std::string value = item.substr(eq + 1);
      base.w[static_cast<int>(a)] = std::stod(value, &used);
      if (used != value.size()) throw std::invalid_argument(value);
    } catch (const std::logic_error&) {
      throw ConfigError(option + ": '" + item + "' has no valid number");
    }
  }
  base.validate(option);
  return base;
}

void writeWeightsFile(const std::filesystem::path& path, const landscape::AttributeWeights& weights,
                      const WeightFitResult* fit) {
  nlohmann::ordered_json j;
  j["format"] = "il-attribute-weights";
  j["version"] = 1;
  for (int a = 0; a < landscape::kAttributeCount; ++a) {
    j["weights"][std::string(landscape::attributeName(landscape::Attribute(a)))] = weights.w[a];
  }
  if (fit) {
    auto& f = j["fit"];
    f["method"] = "coordinate search maximising training mAP";
    f["train_items"] = fit->split.train.size();
    f["test_items"] = fit->split.test.size();
    f["train_map_default"] = fit->train_map_initial;
    f["train_map"] = fit->train_map;
    f["test_map_default"] = fit->test_map_initial;
    f["test_map"] = fit->test_map;
    f["rounds"] = fit->rounds;
  }
  writeTextAtomically(path, j.dump(2) + "\n");
}

landscape::AttributeWeights readWeightsFile(const std::filesystem::path& path) {
  const std::string file = path.string();
  const nlohmann::json j = parseJson(readFile(path), file);
  if (!j.is_object()) throw IoError(file + ": must hold a JSON object");
  for (const auto& [key, value] : j.items()) {
    if (key != "format" && key != "version" && key != "weights" && key != "fit") {
      throw IoError(file + ": unknown key /" + key + " (valid: format, version, weights, fit)");
    }
  }
  if (!j.contains("format") || j["format"] != "il-attribute-weights") {
    throw IoError(file + ": /format must be \"il-attribute-weights\"");
  }
  if (!j.contains("version") || !j["version"].is_number_integer() || j["version"] != 1) {
    throw IoError(file + ": /version must be 1");
  }
  if (!j.contains("weights") || !j["weights"].is_object()) {
    throw IoError(file + ": /weights must be an object");
  }
  landscape::AttributeWeights w;
  const auto& jw = j["weights"];
  for (const auto& [key, value] : jw.items()) {
    try {
      landscape::attributeFromName(key);
    } catch (const ConfigError& e) {
      throw IoError(file + ": /weights/" + key + ": " + e.what());
    }
  }
  for (int a = 0; a < landscape::kAttributeCount; ++a) {
    const std::string name(landscape::attributeName(landscape::Attribute(a)));
    if (!jw.contains(name)) throw IoError(file + ": /weights/" + name + " is required");
    if (!jw[name].is_number()) throw IoError(file + ": /weights/" + name + " must be a number");
    w.w[a] = jw[name].get<double>();
  }
  w.validate(file + ": /weights");
  return w;
}

}  // namespace il::analysis
