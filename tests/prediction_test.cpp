#include "il/analysis/prediction.h"

#include <gtest/gtest.h>

#include "il/core/error.h"
#include "il/core/random.h"

namespace il::analysis {
using namespace il::landscape;  // the signatures and sensors analysed here
namespace {

constexpr int kBins = 8, kSpans = 8;

/// A histogram peaked at `peak` (or flat noise when peak < 0) with random jitter.
std::vector<double> histogram(Rng& rng, int peak) {
  std::vector<double> h(kBins);
  double sum = 0.0;
  for (int b = 0; b < kBins; ++b) {
    h[b] = rng.uniform(0.2, 1.0) + (b == peak ? 6.0 : 0.0);
    sum += h[b];
  }
  for (double& v : h) v /= sum;
  return h;
}

/// Prefixes 1..3 (spans 0..2) are class-blind noise; from prefix 4 on each class has its
/// own peak, as when interactions start alike and differ later.
Signature interaction(int cls, std::uint64_t seed) {
  Rng rng(seed);
  Signature s;
  s.settings.bins = kBins;
  s.settings.time_spans = kSpans;
  s.spans.resize(kSpans);
  for (int k = 0; k < kSpans; ++k) {
    s.spans[k].active_sensors = 4;
    for (auto& h : s.spans[k].histograms) h = histogram(rng, k >= 3 ? 2 * cls + 1 : -1);
  }
  return s;
}

TEST(Prediction, PrecisionRisesOnceClassesDiverge) {
  std::vector<Signature> sigs;
  std::vector<std::string> labels;
  for (int c = 0; c < 3; ++c) {
    for (int i = 0; i < 6; ++i) {
      sigs.push_back(interaction(c, 1000 + 10 * c + i));
      labels.push_back(std::string(1, static_cast<char>('p' + c)));
    }
  }
  const auto results = evaluatePrediction(sigs, labels);
  ASSERT_EQ(results.size(), static_cast<std::size_t>(kSpans));
  for (const auto& r : results) {
    const double p50 = precisionAtRecall(r.retrieval.recall_levels, r.retrieval.precision_at, 0.5);
    if (r.spans <= 3) {
      // Chance level: 5 of the 17 others are relevant.
      EXPECT_LT(p50, 0.6) << "k = " << r.spans;
      EXPECT_LT(r.retrieval.map, 0.55) << "k = " << r.spans;
      EXPECT_LT(r.accuracy, 0.7) << "k = " << r.spans;
    } else {
      EXPECT_GT(p50, 0.95) << "k = " << r.spans;
      EXPECT_GT(r.retrieval.map, 0.95) << "k = " << r.spans;
      EXPECT_DOUBLE_EQ(r.accuracy, 1.0) << "k = " << r.spans;
    }
    EXPECT_EQ(r.predicted.size(), sigs.size());
  }
}

TEST(Prediction, UnseenQueryTakesItsNeighboursLabel) {
  std::vector<Signature> refs;
  std::vector<std::string> labels;
  for (int c = 0; c < 2; ++c) {
    for (int i = 0; i < 4; ++i) {
      refs.push_back(interaction(c, 50 + 10 * c + i));
      labels.push_back(c == 0 ? "pour" : "shed");
    }
  }
  const Signature query = interaction(1, 999);
  PredictionOptions o;
  o.neighbours = 3;
  for (int k = 4; k <= kSpans; ++k) {
    const Prediction p = predictInteraction(query, refs, labels, k, o);
    EXPECT_EQ(p.label, "shed") << "k = " << k;
    ASSERT_EQ(p.neighbours.size(), 3u);
    EXPECT_LE(p.neighbours[0].distance, p.neighbours[1].distance);
    EXPECT_DOUBLE_EQ(p.neighbours[0].distance,
                     distance(query, refs[p.neighbours[0].index], o.weights, k - 1));
  }
  EXPECT_THROW(predictInteraction(query, refs, labels, 0), ConfigError);
  EXPECT_THROW(predictInteraction(query, refs, labels, kSpans + 1), ConfigError);
  o.neighbours = 0;
  EXPECT_THROW(predictInteraction(query, refs, labels, 1, o), ConfigError);
}

TEST(Prediction, VoteTiesGoToTheCloserLabel) {
  // Two votes each for x and y among the 4 nearest; y's voters are closer in total.
  const std::vector<double> d{0.1, 0.15, 0.3, 0.05, 0.9};
  const std::vector<std::string> labels{"x", "y", "x", "y", "z"};
  const Prediction p = voteLabel(d, labels, 4);
  EXPECT_EQ(p.label, "y");
  EXPECT_EQ(voteLabel(d, labels, 1).label, "y");
  EXPECT_EQ(voteLabel(d, labels, 1, 3).label, "x");  // item 3 excluded
}

}  // namespace
}  // namespace il::analysis
