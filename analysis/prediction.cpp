#include "il/analysis/prediction.h"

#include <cmath>
#include <map>

#include "il/analysis/distance_matrix.h"
#include "il/core/error.h"

namespace il::analysis {

void PredictionOptions::validate(const std::string& path) const {
  weights.validate(path + "/weights");
  if (neighbours < 1) {
    throw ConfigError(path + "/neighbours must be >= 1, got " + std::to_string(neighbours));
  }
  retrieval.validate(path + "/retrieval");
}

Prediction voteLabel(std::span<const double> distances, std::span<const std::string> labels,
                     std::size_t count, std::size_t exclude) {
  // Unlabelled references cannot vote for a label.
  std::vector<std::size_t> candidates;
  for (std::size_t j = 0; j < distances.size(); ++j) {
    if (j != exclude && !labels[j].empty()) candidates.push_back(j);
  }
  std::vector<double> sub;
  for (std::size_t j : candidates) sub.push_back(distances[j]);
  Prediction p;
  for (const Neighbour& nb : nearestNeighbours(sub, count)) {
    p.neighbours.push_back({candidates[nb.index], nb.distance});
  }
  struct Tally {
    std::size_t votes = 0;
    double distance = 0.0;
  };
  std::map<std::string, Tally> tally;
  for (const Neighbour& nb : p.neighbours) {
    Tally& t = tally[labels[nb.index]];
    ++t.votes;
    t.distance += nb.distance;
  }
  const Tally* best = nullptr;
  for (const auto& [label, t] : tally) {  // map order: the smaller label wins a full tie
    if (!best || t.votes > best->votes || (t.votes == best->votes && t.distance < best->distance)) {
      best = &t;
      p.label = label;
    }
  }
  return p;
}

Prediction predictInteraction(const landscape::Signature& query,
                              std::span<const landscape::Signature> references,
                              std::span<const std::string> labels, int spans,
                              const PredictionOptions& options) {
  options.validate();
  if (references.empty()) throw DataError("prediction: no reference signatures");
  if (labels.size() != references.size()) {
    throw DataError("prediction: " + std::to_string(labels.size()) + " labels for " +
                    std::to_string(references.size()) + " references");
  }
  const int n = static_cast<int>(query.spans.size());
  if (spans < 1 || spans > n) {
    throw ConfigError("prediction: spans must be in [1, " + std::to_string(n) + "], got " +
                      std::to_string(spans));
  }
  std::vector<double> d(references.size());
  for (std::size_t j = 0; j < references.size(); ++j) {
    d[j] = distance(query, references[j], options.weights, spans - 1);
  }
  return voteLabel(d, labels, static_cast<std::size_t>(options.neighbours));
}

std::vector<SpanPredictionResult> evaluatePrediction(
    std::span<const landscape::Signature> signatures, std::span<const std::string> labels,
    const PredictionOptions& options, std::span<const std::string> names) {
  options.validate();
  if (labels.size() != signatures.size()) {
    throw DataError("prediction: " + std::to_string(labels.size()) + " labels for " +
                    std::to_string(signatures.size()) + " signatures");
  }
  requireLabelledClasses(labels, "prediction");
  std::vector<SpanPredictionResult> out;
  const std::vector<DistanceMatrix> perSpan =
      spanDistanceMatrices(signatures, options.weights, names);
  const std::size_t n = signatures.size();
  for (std::size_t k = 0; k < perSpan.size(); ++k) {
    const DistanceMatrix& d = perSpan[k];
    SpanPredictionResult r;
    r.spans = static_cast<int>(k) + 1;
    r.retrieval = evaluateRetrieval(d, labels, options.retrieval);
    r.predicted.assign(n, "");
    std::size_t evaluated = 0, right = 0;
    for (std::size_t i = 0; i < n; ++i) {
      // Only items that retrieval evaluates (labelled, with a class-mate) count.
      if (std::isnan(r.retrieval.average_precision[i])) continue;
      const std::span<const double> row(d.values().data() + i * n, n);
      r.predicted[i] =
          voteLabel(row, labels, static_cast<std::size_t>(options.neighbours), i).label;
      ++evaluated;
      right += r.predicted[i] == labels[i] ? 1 : 0;
    }
    r.accuracy = evaluated ? static_cast<double>(right) / evaluated : 0.0;
    out.push_back(std::move(r));
  }
  return out;
}

}  // namespace il::analysis
