#include "il/analysis/retrieval.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <numeric>
#include <set>
#include <string_view>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include "il/core/error.h"

namespace il::analysis {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

/// Other items in ascending distance to `query`, ties by index.
std::vector<std::size_t> ranking(const DistanceMatrix& d, std::size_t query) {
  std::vector<std::size_t> order;
  order.reserve(d.size());
  for (std::size_t j = 0; j < d.size(); ++j) {
    if (j != query) order.push_back(j);
  }
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    const double da = d(query, a), db = d(query, b);
    return da < db || (da == db && a < b);
  });
  return order;
}

}  // namespace

void RetrievalOptions::validate(const std::string& path) const {
  if (recall_levels.empty()) throw ConfigError(path + "/recall_levels must not be empty");
  for (std::size_t i = 0; i < recall_levels.size(); ++i) {
    const double r = recall_levels[i];
    if (!(r >= 0.0 && r <= 1.0) || (i > 0 && r <= recall_levels[i - 1])) {
      throw ConfigError(path + "/recall_levels/" + std::to_string(i) + " = " + std::to_string(r) +
                        " must be in [0, 1] and above the previous level");
    }
  }
}

QueryEvaluation evaluateQuery(const DistanceMatrix& d, std::size_t query,
                              const std::vector<bool>& relevant, const RetrievalOptions& options) {
  options.validate();
  std::size_t total = 0;
  for (std::size_t j = 0; j < d.size(); ++j) total += (j != query && relevant[j]) ? 1 : 0;
  if (total == 0) {
    throw DataError("query " + std::to_string(query) + " has no relevant item to retrieve");
  }
  QueryEvaluation q;
  std::size_t hits = 0, rank = 0;
  double apSum = 0.0;
  for (std::size_t j : ranking(d, query)) {
    ++rank;
    if (!relevant[j]) continue;
    ++hits;
    const double precision = static_cast<double>(hits) / rank;
    apSum += precision;
    q.raw_curve.emplace_back(static_cast<double>(hits) / total, precision);
    if (hits == total) break;
  }
  q.average_precision = apSum / total;
  // Interpolated precision: the best precision at any recall >= the level. The raw curve
  // only changes at relevant items, and precision is maximal right at them.
  q.precision_at.resize(options.recall_levels.size(), 0.0);
  for (std::size_t l = 0; l < options.recall_levels.size(); ++l) {
    double best = 0.0;
    for (const auto& [recall, precision] : q.raw_curve) {
      if (recall >= options.recall_levels[l] - 1e-12) best = std::max(best, precision);
    }
    q.precision_at[l] = best;
  }
  return q;
}

void requireLabelledClasses(std::span<const std::string> labels, const std::string& what) {
  std::set<std::string_view> classes;
  std::size_t unlabelled = 0;
  for (const std::string& l : labels) {
    if (l.empty()) {
      ++unlabelled;
    } else {
      classes.insert(l);
    }
  }
  if (classes.size() >= 2) return;
  throw DataError(what + " needs items of at least two labelled classes; " +
                  std::to_string(labels.size()) + " items, " + std::to_string(unlabelled) +
                  " without a label, " + std::to_string(classes.size()) +
                  (classes.size() == 1 ? " class ('" + std::string(*classes.begin()) + "')"
                                       : std::string(" classes")));
}

RetrievalEvaluation evaluateRetrieval(const DistanceMatrix& d, std::span<const std::string> labels,
                                      const RetrievalOptions& options) {
  options.validate();
  if (labels.size() != d.size()) {
    throw DataError("retrieval: " + std::to_string(labels.size()) + " labels for " +
                    std::to_string(d.size()) + " items");
  }
  requireLabelledClasses(labels, "retrieval");
  const std::size_t n = d.size(), levels = options.recall_levels.size();
  std::map<std::string, std::size_t> classIndex;
  for (const auto& l : labels) {
    if (!l.empty()) classIndex.emplace(l, 0);
  }
  RetrievalEvaluation out;
  out.recall_levels = options.recall_levels;
  out.average_precision.assign(n, kNaN);
  out.precision_at.assign(levels, 0.0);
  for (auto& [label, index] : classIndex) {
    index = out.classes.size();
    ClassRetrieval c;
    c.label = label;
    c.precision_at.assign(levels, 0.0);
    out.classes.push_back(std::move(c));
  }
  for (const auto& l : labels) {
    if (!l.empty()) ++out.classes[classIndex[l]].items;
  }
  // Queries are independent: evaluate them in parallel, then sum in index order so that
  // the figures are bit-identical at any thread count.
  std::vector<QueryEvaluation> perQuery(n);
  std::vector<char> evaluated(n, 0);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n), [&](const auto& r) {
    std::vector<bool> relevant(n);
    for (std::size_t i = r.begin(); i != r.end(); ++i) {
      if (labels[i].empty() || out.classes[classIndex.at(labels[i])].items < 2) continue;
      for (std::size_t j = 0; j < n; ++j) relevant[j] = labels[j] == labels[i];
      perQuery[i] = evaluateQuery(d, i, relevant, options);
      evaluated[i] = 1;
    }
  });
  double apSum = 0.0;
  std::vector<double> classApSum(out.classes.size(), 0.0);
  for (std::size_t i = 0; i < n; ++i) {
    if (!evaluated[i]) continue;
    const std::size_t k = classIndex.at(labels[i]);
    ClassRetrieval& c = out.classes[k];
    const QueryEvaluation& q = perQuery[i];
    out.average_precision[i] = q.average_precision;
    apSum += q.average_precision;
    classApSum[k] += q.average_precision;
    ++c.queries;
    ++out.queries;
    for (std::size_t l = 0; l < levels; ++l) {
      c.precision_at[l] += q.precision_at[l];
      out.precision_at[l] += q.precision_at[l];
    }
  }
  for (std::size_t k = 0; k < out.classes.size(); ++k) {
    ClassRetrieval& c = out.classes[k];
    if (c.queries == 0) {
      c.map = kNaN;
      std::fill(c.precision_at.begin(), c.precision_at.end(), kNaN);
      continue;
    }
    c.map = classApSum[k] / c.queries;
    for (double& p : c.precision_at) p /= c.queries;
  }
  if (out.queries == 0) {
    out.map = kNaN;
    std::fill(out.precision_at.begin(), out.precision_at.end(), kNaN);
  } else {
    out.map = apSum / out.queries;
    for (double& p : out.precision_at) p /= out.queries;
  }
  return out;
}

std::vector<Neighbour> nearestNeighbours(std::span<const double> distances, std::size_t k,
                                         std::size_t exclude) {
  std::vector<std::size_t> order;
  for (std::size_t j = 0; j < distances.size(); ++j) {
    if (j != exclude) order.push_back(j);
  }
  const std::size_t keep = std::min(k, order.size());
  std::partial_sort(order.begin(), order.begin() + keep, order.end(),
                    [&](std::size_t a, std::size_t b) {
                      return distances[a] < distances[b] || (distances[a] == distances[b] && a < b);
                    });
  std::vector<Neighbour> out;
  for (std::size_t r = 0; r < keep; ++r) out.push_back({order[r], distances[order[r]]});
  return out;
}

double precisionAtRecall(std::span<const double> recallLevels, std::span<const double> precision,
                         double recall) {
  if (recallLevels.empty() || recallLevels.size() != precision.size()) return kNaN;
  if (recall <= recallLevels.front()) return precision.front();
  for (std::size_t l = 1; l < recallLevels.size(); ++l) {
    if (recall <= recallLevels[l]) {
      const double t = (recall - recallLevels[l - 1]) / (recallLevels[l] - recallLevels[l - 1]);
      return precision[l - 1] + t * (precision[l] - precision[l - 1]);
    }
  }
  return precision.back();
}

}  // namespace il::analysis
