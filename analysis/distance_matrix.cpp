#include "il/analysis/distance_matrix.h"

#include <cmath>
#include <sstream>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include "il/core/error.h"

namespace il::analysis {
namespace {

std::string itemName(std::span<const std::string> names, std::size_t i) {
  if (i < names.size()) return "item '" + names[i] + "'";
  return "item " + std::to_string(i);
}

int checkedSpan(std::span<const landscape::Signature> signatures, int span) {
  if (signatures.empty()) return span;
  const int spans = static_cast<int>(signatures.front().spans.size());
  if (spans == 0) throw ConfigError("signatures hold no spans");
  if (span < -1 || span >= spans) {
    throw ConfigError("span " + std::to_string(span) + " out of range [0, " +
                      std::to_string(spans - 1) + "]");
  }
  return span < 0 ? spans - 1 : span;
}

}  // namespace

DistanceMatrix DistanceMatrix::subset(std::span<const std::size_t> rows) const {
  DistanceMatrix out(rows.size());
  for (std::size_t a = 0; a < rows.size(); ++a) {
    for (std::size_t b = 0; b < rows.size(); ++b) out(a, b) = (*this)(rows[a], rows[b]);
  }
  return out;
}

void DistanceMatrix::validate(const std::string& source) const {
  for (std::size_t i = 0; i < n_; ++i) {
    for (std::size_t j = 0; j < n_; ++j) {
      const double v = (*this)(i, j);
      std::string what;
      if (!std::isfinite(v) || v < 0.0) {
        what = "must be finite and >= 0";
      } else if (i == j && v != 0.0) {
        what = "diagonal must be 0";
      } else if (v != (*this)(j, i)) {
        what = "must equal (" + std::to_string(j) + ", " + std::to_string(i) + ")";
      }
      if (!what.empty()) {
        std::ostringstream msg;
        msg.precision(17);
        msg << source << ": entry (" << i << ", " << j << ") = " << v << " " << what;
        throw DataError(msg.str());
      }
    }
  }
}

DistanceMatrix pairwiseDistances(std::size_t n,
                                 const std::function<double(std::size_t, std::size_t)>& dist,
                                 const ProgressFn& progress) {
  DistanceMatrix m(n);
  // Row i owns the pairs (i, j > i); each entry and its mirror are written by one task only.
  // Rows go in about 32 bands of equal pair counts, each band in parallel, so that progress
  // is reported between bands from this thread.
  const std::size_t total = n * (n - (n > 0 ? 1 : 0)) / 2;
  std::size_t done = 0, row = 0;
  while (row < n) {
    std::size_t end = row, pairs = 0;
    while (end < n && (pairs == 0 || pairs < total / 32)) pairs += n - 1 - end++;
    tbb::parallel_for(tbb::blocked_range<std::size_t>(row, end, 1),
                      [&](const tbb::blocked_range<std::size_t>& r) {
                        for (std::size_t i = r.begin(); i != r.end(); ++i) {
                          for (std::size_t j = i + 1; j < n; ++j) {
                            const double d = dist(i, j);
                            m(i, j) = d;
                            m(j, i) = d;
                          }
                        }
                      });
    done += pairs;
    row = end;
    report(progress, "distances", total ? double(done) / double(total) : 1.0);
  }
  return m;
}

void checkAllComparable(std::span<const landscape::Signature> signatures,
                        std::span<const std::string> names) {
  for (std::size_t i = 1; i < signatures.size(); ++i) {
    try {
      landscape::checkComparable(signatures[0], signatures[i]);
    } catch (const IncompatibleError& e) {
      throw IncompatibleError(itemName(names, i) + " vs " + itemName(names, 0) + ": " + e.what());
    }
  }
}

DistanceMatrix signatureDistanceMatrix(std::span<const landscape::Signature> signatures,
                                       const landscape::AttributeWeights& weights, int span,
                                       std::span<const std::string> names,
                                       const ProgressFn& progress) {
  checkAllComparable(signatures, names);
  weights.validate();
  const int k = checkedSpan(signatures, span);
  // landscape::distance checks comparability per call; done once above, so the loop
  // repeats only its arithmetic (same order: bit-identical results).
  return pairwiseDistances(
      signatures.size(),
      [&](std::size_t i, std::size_t j) {
        const landscape::SpanHistograms& a = signatures[i].spans[k];
        const landscape::SpanHistograms& b = signatures[j].spans[k];
        double sum = 0.0;
        for (int t = 0; t < landscape::kAttributeCount; ++t) {
          sum += weights.w[t] * landscape::bhattacharyyaDistance(a.histograms[t], b.histograms[t]);
        }
        return sum / landscape::kAttributeCount;
      },
      progress);
}

std::array<DistanceMatrix, landscape::kAttributeCount> attributeDistanceMatrices(
    std::span<const landscape::Signature> signatures, int span,
    std::span<const std::string> names) {
  checkAllComparable(signatures, names);
  const int k = checkedSpan(signatures, span);
  std::array<DistanceMatrix, landscape::kAttributeCount> out;
  for (int t = 0; t < landscape::kAttributeCount; ++t) {
    out[t] = pairwiseDistances(signatures.size(), [&](std::size_t i, std::size_t j) {
      return landscape::bhattacharyyaDistance(signatures[i].spans[k].histograms[t],
                                              signatures[j].spans[k].histograms[t]);
    });
  }
  return out;
}

DistanceMatrix combineAttributeMatrices(
    const std::array<DistanceMatrix, landscape::kAttributeCount>& perAttribute,
    const landscape::AttributeWeights& weights) {
  weights.validate();
  const std::size_t n = perAttribute[0].size();
  for (const auto& m : perAttribute) {
    if (m.size() != n) throw DataError("attribute distance matrices differ in size");
  }
  return pairwiseDistances(n, [&](std::size_t i, std::size_t j) {
    double sum = 0.0;
    for (int t = 0; t < landscape::kAttributeCount; ++t)
      sum += weights.w[t] * perAttribute[t](i, j);
    return sum / landscape::kAttributeCount;
  });
}

std::vector<DistanceMatrix> spanDistanceMatrices(std::span<const landscape::Signature> signatures,
                                                 const landscape::AttributeWeights& weights,
                                                 std::span<const std::string> names) {
  checkAllComparable(signatures, names);
  std::vector<DistanceMatrix> out;
  if (signatures.empty()) return out;
  const int spans = static_cast<int>(signatures.front().spans.size());
  for (int k = 0; k < spans; ++k) {
    out.push_back(signatureDistanceMatrix(signatures, weights, k, names));
  }
  return out;
}

}  // namespace il::analysis
