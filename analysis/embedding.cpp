#include "il/analysis/embedding.h"

#include <cmath>
#include <limits>
#include <map>

#include <Eigen/Eigenvalues>

#include "il/analysis/retrieval.h"
#include "il/core/error.h"

namespace il::analysis {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

double ratioOf(double external, double internal) {
  if (std::isnan(external) || std::isnan(internal)) return kNaN;
  if (internal == 0.0) {
    return external == 0.0 ? kNaN : std::numeric_limits<double>::infinity();
  }
  return external / internal;
}

}  // namespace

Embedding classicalMds(const DistanceMatrix& d, int dims) {
  if (dims < 1) throw ConfigError("mds: dims must be >= 1, got " + std::to_string(dims));
  const auto n = static_cast<Eigen::Index>(d.size());
  if (n < 2) throw DataError("mds: needs at least 2 items, got " + std::to_string(n));
  d.validate("mds distance matrix");
  Eigen::MatrixXd sq(n, n);
  for (Eigen::Index i = 0; i < n; ++i) {
    for (Eigen::Index j = 0; j < n; ++j) sq(i, j) = d(i, j) * d(i, j);
  }
  // B = -1/2 J D² J, written as row/column/grand mean removal (O(n²) instead of two
  // dense products).
  const Eigen::VectorXd rowMean = sq.rowwise().mean();
  const double grandMean = rowMean.mean();
  Eigen::MatrixXd b(n, n);
  for (Eigen::Index i = 0; i < n; ++i) {
    for (Eigen::Index j = 0; j < n; ++j) {
      b(i, j) = -0.5 * (sq(i, j) - rowMean(i) - rowMean(j) + grandMean);
    }
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> solver(b);
  if (solver.info() != Eigen::Success) throw DataError("mds: eigen decomposition failed");
  // Eigen sorts ascending; we want descending.
  Embedding e;
  e.eigenvalues.resize(n);
  double absSum = 0.0;
  for (Eigen::Index k = 0; k < n; ++k) {
    e.eigenvalues[k] = solver.eigenvalues()(n - 1 - k);
    absSum += std::abs(e.eigenvalues[k]);
  }
  e.coordinates = Eigen::MatrixXd::Zero(n, dims);
  double used = 0.0;
  for (int k = 0; k < dims && k < n; ++k) {
    const double lambda = e.eigenvalues[k];
    if (lambda <= 0.0) continue;
    used += lambda;
    Eigen::VectorXd v = solver.eigenvectors().col(n - 1 - k);
    Eigen::Index top = 0;
    v.cwiseAbs().maxCoeff(&top);
    if (v(top) < 0.0) v = -v;
    e.coordinates.col(k) = std::sqrt(lambda) * v;
  }
  e.explained = absSum > 0.0 ? used / absSum : 0.0;
  return e;
}

DistanceRatios classDistanceRatios(const DistanceMatrix& d, std::span<const std::string> labels) {
  if (labels.size() != d.size()) {
    throw DataError("class ratios: " + std::to_string(labels.size()) + " labels for " +
                    std::to_string(d.size()) + " items");
  }
  requireLabelledClasses(labels, "class ratios");
  std::map<std::string, std::size_t> index;
  for (const auto& l : labels) {
    if (!l.empty()) index.emplace(l, 0);
  }
  DistanceRatios out;
  for (auto& [label, k] : index) {
    k = out.classes.size();
    out.classes.push_back({label});
  }
  const std::size_t c = out.classes.size(), n = d.size();
  std::vector<double> inSum(c, 0.0), exSum(c, 0.0);
  std::vector<std::size_t> inCount(c, 0), exCount(c, 0);
  double allIn = 0.0, allEx = 0.0;
  std::size_t allInCount = 0, allExCount = 0;
  for (std::size_t i = 0; i < n; ++i) {
    if (labels[i].empty()) continue;
    const std::size_t ci = index[labels[i]];
    ++out.classes[ci].items;
    for (std::size_t j = i + 1; j < n; ++j) {
      if (labels[j].empty()) continue;
      const std::size_t cj = index[labels[j]];
      if (ci == cj) {
        inSum[ci] += d(i, j);
        ++inCount[ci];
        allIn += d(i, j);
        ++allInCount;
      } else {
        // An external pair counts for both classes it joins.
        exSum[ci] += d(i, j);
        ++exCount[ci];
        exSum[cj] += d(i, j);
        ++exCount[cj];
        allEx += d(i, j);
        ++allExCount;
      }
    }
  }
  auto mean = [](double s, std::size_t k) { return k ? s / static_cast<double>(k) : kNaN; };
  for (std::size_t k = 0; k < c; ++k) {
    ClassDistanceRatio& r = out.classes[k];
    r.internal_mean = mean(inSum[k], inCount[k]);
    r.external_mean = mean(exSum[k], exCount[k]);
    r.ratio = ratioOf(r.external_mean, r.internal_mean);
  }
  out.overall.label = "all";
  for (const auto& r : out.classes) out.overall.items += r.items;
  out.overall.internal_mean = mean(allIn, allInCount);
  out.overall.external_mean = mean(allEx, allExCount);
  out.overall.ratio = ratioOf(out.overall.external_mean, out.overall.internal_mean);
  return out;
}

}  // namespace il::analysis
