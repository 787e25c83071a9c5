#pragma once
/// @file
/// @brief Internal to the CLI: what `landscape retrieve`, `embed`, `predict` and `report`
/// share (apps/cmd_analysis.cpp): their options, the descriptors of a dataset's items (the
/// geometry baselines cached beside the analysis) and their distance matrix.

#include <filesystem>
#include <string>
#include <vector>

#include "il/analysis/distance_matrix.h"
#include "il/analysis/light_field.h"
#include "il/analysis/shape_distribution.h"
#include "il/apps/command.h"
#include "il/landscape/signature.h"
#include "il/scenes/dataset_folder.h"

namespace il::apps::dataset_analysis {

/// Options shared by the analysis commands.
struct AnalysisArgs {
  std::string dataset, output, weights, weights_file, descriptor = "signature";
  // retrieve
  std::string query;
  std::size_t k = 5;
  bool fit = false;
  double train_fraction = 0.5;
  // predict
  int neighbours = 1;
  /// Sum this many adjacent histogram bins (landscape::mergeBins); 0: the dataset's own
  /// (DatasetFolder::merge_bins, from its spec's `merge_bins`).
  int merge_bins = 0;
};

enum class Descriptor { Signature, D2, Lfd };

analysis::D2Options d2Options(const CommonOptions& common);
analysis::LfdOptions lfdOptions(const CommonOptions& common);
/// The D2 and LFD descriptors of every item's object.ply, cached in OUT/<kind>_cache/; an
/// entry is reused only when the mesh bytes (hash) and the options match.
std::vector<analysis::ShapeDistribution> readD2(const scenes::DatasetFolder& ds,
                                                const std::filesystem::path& out,
                                                const analysis::D2Options& o,
                                                const ProgressFn& progress);
std::vector<analysis::LightFieldDescriptor> readLfd(const scenes::DatasetFolder& ds,
                                                    const std::filesystem::path& out,
                                                    const analysis::LfdOptions& o,
                                                    const ProgressFn& progress);
/// --merge-bins, or the dataset's own.
int mergeBinsOf(const scenes::DatasetFolder& ds, const AnalysisArgs& a);
/// The dataset's signatures as the analysis compares them (--merge-bins applied).
std::vector<landscape::Signature> analysedSignatures(const scenes::DatasetFolder& ds,
                                                     const AnalysisArgs& a,
                                                     const ProgressFn& progress);
/// --output, or DATASET/analysis.
std::filesystem::path outputDir(const AnalysisArgs& a);
/// --weights-file, then --weights over it.
landscape::AttributeWeights resolveWeights(const AnalysisArgs& a);
/// The --descriptor chosen; the geometry baselines take no attribute weights.
Descriptor descriptorOf(const AnalysisArgs& a);
/// "every K adjacent bins merged" when signatures are compared merged, else "".
std::string mergeNote(const scenes::DatasetFolder& ds, const AnalysisArgs& a);
/// The distance matrix of the chosen descriptor over the dataset's items.
analysis::DistanceMatrix datasetDistances(const scenes::DatasetFolder& ds, const AnalysisArgs& a,
                                          const CommonOptions& common);

}  // namespace il::apps::dataset_analysis
