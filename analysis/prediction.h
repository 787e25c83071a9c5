#pragma once
/// @file
/// @brief Interaction prediction from time-span prefixes (paper, "Interaction Prediction").
///
/// A signature stores N prefix signatures: prefix k (1-based) covers the first k of N equal
/// time spans. An unseen interaction of which only k spans are known is compared with
/// prefix k of every reference ("compare it to the signatures in the database that cover
/// the same number of time spans") and takes the label of its nearest references.

#include <cstddef>
#include <span>
#include <string>
#include <vector>

#include "il/analysis/retrieval.h"
#include "il/landscape/signature.h"

namespace il::analysis {

/// Options of predictInteraction / evaluatePrediction.
struct PredictionOptions {
  landscape::AttributeWeights weights;
  /// References that vote on the label (majority; ties go to the label whose voters are
  /// closer in total, then to the smaller label).
  int neighbours = 1;
  RetrievalOptions retrieval;
  /// @throw ConfigError naming `path` and the value.
  void validate(const std::string& path = "prediction") const;
};

/// The label predicted for one query prefix.
struct Prediction {
  std::string label;
  std::vector<Neighbour> neighbours;  ///< the voters, nearest first (indices into references)
};

/// @brief Classifies `query` from its first `spans` time spans.
/// @param spans number of known spans k, 1..N.
/// @throw IncompatibleError when the query and a reference are not comparable;
///        ConfigError for spans out of range or bad options; DataError when there are no
///        references or labels and references differ in count.
Prediction predictInteraction(const landscape::Signature& query,
                              std::span<const landscape::Signature> references,
                              std::span<const std::string> labels, int spans,
                              const PredictionOptions& options = {});

/// Leave-one-out evaluation for one k.
struct SpanPredictionResult {
  int spans = 0;                       ///< k, 1-based
  RetrievalEvaluation retrieval;       ///< precision-recall and mAP of prefix k as a query
  double accuracy = 0.0;               ///< share of evaluated items whose predicted label is right
  std::vector<std::string> predicted;  ///< per item ("" for unlabelled items)
};

/// @brief For k = 1..N: every labelled item in turn is the unseen interaction, all others
/// are the references; prefix k is compared with prefix k. Reports precision-recall and
/// mAP per k (as retrieval: see retrieval.h) and nearest-neighbour accuracy.
/// @throw as predictInteraction, plus IncompatibleError naming items by `names`.
std::vector<SpanPredictionResult> evaluatePrediction(
    std::span<const landscape::Signature> signatures, std::span<const std::string> labels,
    const PredictionOptions& options = {}, std::span<const std::string> names = {});

/// @brief Majority vote of the `count` nearest items of row `query` (excluding itself)
/// by `distances`, with the tie rule of PredictionOptions::neighbours.
Prediction voteLabel(std::span<const double> distances, std::span<const std::string> labels,
                     std::size_t count, std::size_t exclude = static_cast<std::size_t>(-1));

}  // namespace il::analysis
