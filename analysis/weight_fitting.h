#pragma once
/// @file
/// @brief Learning the attribute weights of the signature distance from labelled data.
///
/// The paper found its weights "by experimentation". We learn them by coordinate search:
/// start from the default weights; for each attribute in turn, try multiplying its weight
/// by each factor of `factors` (a zero weight tries `restart_values` instead) and keep the
/// candidate with the highest training mAP, only if it beats the current one by more than
/// `min_gain`; repeat rounds until one changes nothing or `max_rounds` is reached. mAP is
/// piecewise constant in the weights, so a gradient method has nothing to follow; a
/// coordinate search over multiplicative steps is simple, deterministic and scale-free.
/// The distance is linear in the weights, so the per-attribute distance matrices are
/// computed once and recombined for every candidate. The result is scaled so that the
/// weights sum to |A| = 6 (rankings do not change under scaling, and the distance then
/// stays in [0, 1]).

#include <array>
#include <cstdint>
#include <filesystem>
#include <span>
#include <string>
#include <vector>

#include "il/analysis/distance_matrix.h"
#include "il/landscape/signature.h"

namespace il::analysis {

/// Options of fitWeights.
struct WeightFitOptions {
  /// Share of each class put in the training split, in (0, 1).
  double train_fraction = 0.5;
  std::uint64_t seed = 1;
  landscape::AttributeWeights initial;
  std::vector<double> factors{0.0, 0.25, 0.5, 2.0, 4.0};
  std::vector<double> restart_values{0.5, 1.0, 2.0};
  int max_rounds = 8;
  double min_gain = 1e-9;
  /// @throw ConfigError naming `path` and the value.
  void validate(const std::string& path = "fit_weights") const;
};

/// Indices of the training and held-out items.
struct TrainTestSplit {
  std::vector<std::size_t> train, test;
};

/// @brief Stratified split: within each class (items in index order) a Fisher-Yates
/// shuffle by Rng(Rng::mix(seed, class ordinal)) picks round(fraction * n) training items,
/// at least 1 and, for n >= 2, at most n - 1 (so that both splits can query the class). A
/// class of one item goes to training. Unlabelled items go to neither split. Both index
/// lists are ascending. Same labels and seed, same split, on every platform.
/// @throw ConfigError for a fraction outside (0, 1).
TrainTestSplit splitByClass(std::span<const std::string> labels, double trainFraction,
                            std::uint64_t seed);

/// Result of fitWeights.
struct WeightFitResult {
  landscape::AttributeWeights weights;
  landscape::AttributeWeights initial;
  TrainTestSplit split;
  double train_map_initial = 0.0, train_map = 0.0;
  /// mAP with queries and database both restricted to the held-out items.
  double test_map_initial = 0.0, test_map = 0.0;
  int rounds = 0;
  int evaluations = 0;  ///< candidate weight vectors tried
};

/// @brief Learns weights on the training split of the per-attribute matrices.
/// @throw ConfigError for bad options; DataError when the training split has no class with
///        two items (nothing to learn from) or labels and matrices differ in size.
WeightFitResult fitWeights(
    const std::array<DistanceMatrix, landscape::kAttributeCount>& perAttribute,
    std::span<const std::string> labels, const WeightFitOptions& options = {});

/// One labelled dataset for fitWeightsJointly.
struct LabelledAttributeMatrices {
  std::array<DistanceMatrix, landscape::kAttributeCount> per_attribute;
  std::vector<std::string> labels;
};

/// Result of fitWeightsJointly.
struct JointWeightFit {
  landscape::AttributeWeights weights, initial;
  double mean_map_initial = 0.0, mean_map = 0.0;  ///< over the datasets
  std::vector<double> maps_initial, maps;         ///< per dataset, in their order
  int rounds = 0;
  int evaluations = 0;
};

/// @brief The coordinate search of fitWeights over several datasets at once, maximising the
/// mean over `datasets` of each one's leave-one-out mAP over all its items. There is no
/// split: what is held out is other datasets (a default must serve a collection it was not
/// fitted on; `landscape experiments run weights` fits on three families and tests on the
/// fourth).
/// @throw ConfigError for bad options; DataError for no datasets, a label count that does not
///        match, or a dataset without two labelled classes.
JointWeightFit fitWeightsJointly(std::span<const LabelledAttributeMatrices> datasets,
                                 const WeightFitOptions& options = {});

/// @brief Parses "dilatation=2,orientation=1.5" onto `base` (unnamed attributes keep
/// theirs) and validates the result.
/// @param option the option name for messages (e.g. "--weights").
/// @throw ConfigError naming the option and the bad item.
landscape::AttributeWeights parseWeightSpec(const std::string& text, const std::string& option,
                                            landscape::AttributeWeights base = {});

/// @brief Writes weights as JSON {"format": "il-attribute-weights", "version": 1,
/// "weights": {name: value, ...}, "fit": {...}} atomically; `fit` may be null.
void writeWeightsFile(const std::filesystem::path& path, const landscape::AttributeWeights& weights,
                      const WeightFitResult* fit = nullptr);

/// @brief Reads a weights file: "weights" must name all six attributes; "fit" is ignored.
/// @throw IoError naming the file and the JSON key that is missing, unknown or ill-typed;
///        ConfigError (naming the file) for an invalid weight.
landscape::AttributeWeights readWeightsFile(const std::filesystem::path& path);

}  // namespace il::analysis
