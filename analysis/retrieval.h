#pragma once
/// @file
/// @brief Retrieval evaluation on a distance matrix: precision-recall, average precision,
/// mAP per class and overall, and k nearest neighbours.
///
/// Conventions (the paper counts "true and false positives until we recall all shapes from
/// a given class"):
/// - query i ranks every other item j != i by ascending d(i, j); ties are broken by the
///   smaller index, so rankings are deterministic;
/// - relevant = same label; R = number of other items with the query's label;
/// - at rank r (1-based): precision P(r) = TP(r)/r, recall = TP(r)/R;
/// - AP = (1/R) Σ over the ranks r of relevant items of P(r) (non-interpolated AP);
/// - items with an empty label, or whose class has no other member (R = 0), are not
///   evaluated as queries (their AP is NaN) but stay in the database as distractors;
/// - class mAP = mean AP of the class's evaluated queries; overall mAP = mean AP over all
///   evaluated queries (so large classes weigh more, as in the usual retrieval mAP);
/// - precision-recall curves use interpolated precision p(ρ) = max_{recall >= ρ} P at fixed
///   recall levels (default 0, 0.1, ..., 1: the 11-point TREC curve), averaged over queries.

#include <cstddef>
#include <span>
#include <string>
#include <vector>

#include "il/analysis/distance_matrix.h"

namespace il::analysis {

/// Options of evaluateRetrieval.
struct RetrievalOptions {
  /// Recall levels of the precision-recall curves, ascending, in [0, 1].
  std::vector<double> recall_levels{0.0, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 1.0};
  /// @throw ConfigError naming `path` when the levels are empty, outside [0,1] or unsorted.
  void validate(const std::string& path = "retrieval") const;
};

/// Precision-recall and AP of one query.
struct QueryEvaluation {
  double average_precision = 0.0;
  /// Interpolated precision at each recall level.
  std::vector<double> precision_at;
  /// (recall, precision) after each relevant item, in rank order (the raw curve).
  std::vector<std::pair<double, double>> raw_curve;
};

/// @brief Evaluates query `query` against the ranking of all other items.
/// @param relevant relevant[j] tells whether j counts as a true positive (j == query ignored).
/// @throw DataError when no other item is relevant.
QueryEvaluation evaluateQuery(const DistanceMatrix& d, std::size_t query,
                              const std::vector<bool>& relevant,
                              const RetrievalOptions& options = {});

/// Precision-recall and mAP of one class.
struct ClassRetrieval {
  std::string label;
  std::size_t items = 0;    ///< items carrying the label
  std::size_t queries = 0;  ///< items evaluated (0 when the class has a single member)
  double map = 0.0;         ///< NaN when queries == 0
  std::vector<double> precision_at;
};

/// Evaluation of every item as a query.
struct RetrievalEvaluation {
  std::vector<double> recall_levels;
  std::vector<double> average_precision;  ///< per item; NaN when not evaluated
  std::vector<ClassRetrieval> classes;    ///< sorted by label
  std::size_t queries = 0;
  double map = 0.0;  ///< NaN when no item could be evaluated
  std::vector<double> precision_at;
};

/// @brief Every item as a query against all others (leave-one-out retrieval).
/// @throw DataError when labels.size() != d.size().
/// @brief Throws DataError unless `labels` name at least two classes ("" is unlabelled).
/// Retrieval, class ratios, prediction and weight fitting compare classes: with one class
/// every item is relevant to every query (mAP 1), with none nothing is (nan). `what` starts
/// the message ("retrieval").
void requireLabelledClasses(std::span<const std::string> labels, const std::string& what);

/// @throw DataError as requireLabelledClasses, or when labels and matrix differ in size.
RetrievalEvaluation evaluateRetrieval(const DistanceMatrix& d, std::span<const std::string> labels,
                                      const RetrievalOptions& options = {});

/// A neighbour of a query.
struct Neighbour {
  std::size_t index = 0;
  double distance = 0.0;
};

/// @brief The k items closest by `distances` (ascending, ties by index), skipping `exclude`.
/// @param exclude an index to leave out (the query itself), or SIZE_MAX for none.
std::vector<Neighbour> nearestNeighbours(std::span<const double> distances, std::size_t k,
                                         std::size_t exclude = static_cast<std::size_t>(-1));

/// Precision of a curve at `recall` by linear interpolation between the curve's levels.
double precisionAtRecall(std::span<const double> recallLevels, std::span<const double> precision,
                         double recall);

}  // namespace il::analysis
