#include "il/analysis/weight_fitting.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <set>

#include "il/analysis/retrieval.h"
#include "il/core/atomic_file.h"
#include "il/core/error.h"
#include "il/core/random.h"

namespace il::analysis {
using namespace il::landscape;  // the signatures and sensors analysed here
namespace {

constexpr int kBins = 8;

std::vector<double> histogram(Rng& rng, int peak, double height) {
  std::vector<double> h(kBins);
  double sum = 0.0;
  for (int b = 0; b < kBins; ++b) {
    h[b] = rng.uniform() + (b == peak ? height : 0.0);
    sum += h[b];
  }
  for (double& v : h) v /= sum;
  return h;
}

/// Only `carrier` (vorticity by default) carries the class (a weak peak); every other
/// attribute is strong noise whose peak moves at random, so the default weights (vorticity
/// 1 of 7) retrieve poorly.
Signature item(int cls, Rng& rng, Attribute carrier = Attribute::Vorticity) {
  Signature s;
  s.settings.bins = kBins;
  s.settings.time_spans = 1;
  s.spans.resize(1);
  s.spans[0].active_sensors = 1;
  for (int a = 0; a < kAttributeCount; ++a) {
    const bool signal = a == static_cast<int>(carrier);
    s.spans[0].histograms[a] = signal ? histogram(rng, 2 * cls, 1.5)
                                      : histogram(rng, static_cast<int>(rng.below(kBins)), 3.0);
  }
  return s;
}

struct Synthetic {
  std::vector<Signature> sigs;
  std::vector<std::string> labels;
};

Synthetic synthetic(Attribute carrier = Attribute::Vorticity, std::uint64_t seed = 11) {
  Rng rng(seed);
  Synthetic s;
  for (int i = 0; i < 36; ++i) {
    s.sigs.push_back(item(i % 3, rng, carrier));
    s.labels.push_back("class" + std::to_string(i % 3));
  }
  return s;
}

TEST(WeightFitting, RaisesTheSeparatingAttributeAndImprovesHeldOutMap) {
  const Synthetic s = synthetic();
  const auto per = attributeDistanceMatrices(s.sigs);
  const WeightFitResult r = fitWeights(per, s.labels);
  const int vort = static_cast<int>(Attribute::Vorticity);
  double sum = 0.0;
  for (double v : r.weights.w) sum += v;
  EXPECT_NEAR(sum, kAttributeCount, 1e-12);
  // Vorticity's share of the total weight grows beyond its default 1/7 and dominates.
  EXPECT_GT(r.weights.w[vort] / sum, 0.5) << r.weights.w[vort];
  for (int a = 0; a < kAttributeCount; ++a) {
    if (a != vort) {
      EXPECT_LT(r.weights.w[a], r.weights.w[vort]);
    }
  }
  EXPECT_GT(r.train_map, r.train_map_initial + 0.1);
  EXPECT_GT(r.test_map, r.test_map_initial + 0.1);
  EXPECT_GT(r.test_map, 0.8);
  // The reported held-out figure is a plain retrieval on the held-out items.
  std::vector<std::string> testLabels;
  for (std::size_t i : r.split.test) testLabels.push_back(s.labels[i]);
  EXPECT_DOUBLE_EQ(
      r.test_map,
      evaluateRetrieval(combineAttributeMatrices(per, r.weights).subset(r.split.test), testLabels)
          .map);
  // Deterministic.
  EXPECT_EQ(fitWeights(per, s.labels).weights.w, r.weights.w);
}

TEST(WeightFitting, AJointFitServesEveryDataset) {
  // Vorticity carries one dataset's classes, tensor magnitude the other's: a joint fit must
  // weigh both above every noise attribute and raise the mean mAP, and each dataset's figure
  // is a plain retrieval under the fitted weights. (Not each dataset's mAP: the greedy search
  // takes tensor magnitude's large gain on the second, which costs the first a little.)
  std::vector<LabelledAttributeMatrices> data;
  for (const auto& [carrier, seed] :
       {std::pair{Attribute::Vorticity, 11u}, std::pair{Attribute::TensorMagnitude, 12u}}) {
    const Synthetic s = synthetic(carrier, seed);
    data.push_back({attributeDistanceMatrices(s.sigs), s.labels});
  }
  const JointWeightFit r = fitWeightsJointly(data);
  const double vort = r.weights.w[int(Attribute::Vorticity)];
  const double tensor = r.weights.w[int(Attribute::TensorMagnitude)];
  for (int a = 0; a < kAttributeCount; ++a) {
    if (a != int(Attribute::Vorticity) && a != int(Attribute::TensorMagnitude)) {
      EXPECT_LT(r.weights.w[a], std::min(vort, tensor)) << a;
    }
  }
  ASSERT_EQ(r.maps.size(), 2u);
  for (std::size_t k = 0; k < 2; ++k) {
    EXPECT_DOUBLE_EQ(r.maps[k],
                     evaluateRetrieval(combineAttributeMatrices(data[k].per_attribute, r.weights),
                                       data[k].labels)
                         .map);
  }
  EXPECT_NEAR(r.mean_map, 0.5 * (r.maps[0] + r.maps[1]), 1e-12);
  EXPECT_GT(r.mean_map, r.mean_map_initial + 0.1);
  EXPECT_THROW(fitWeightsJointly({}), DataError);
}

TEST(WeightFitting, SplitIsStratifiedDisjointAndSeeded) {
  std::vector<std::string> labels;
  for (int i = 0; i < 20; ++i) labels.push_back(i < 12 ? "a" : (i < 19 ? "b" : "c"));
  labels.push_back("");
  const TrainTestSplit s = splitByClass(labels, 0.5, 4);
  // a: 6 of 12, b: round(3.5) = 4 of 7, c (one item): training; "" nowhere.
  EXPECT_EQ(s.train.size(), 6u + 4u + 1u);
  EXPECT_EQ(s.test.size(), 6u + 3u);
  std::set<std::size_t> all(s.train.begin(), s.train.end());
  for (std::size_t i : s.test) EXPECT_TRUE(all.insert(i).second) << i << " in both";
  EXPECT_EQ(all.size(), 20u);
  EXPECT_FALSE(all.count(20));
  EXPECT_TRUE(std::is_sorted(s.train.begin(), s.train.end()));
  EXPECT_EQ(splitByClass(labels, 0.5, 4).train, s.train);
  EXPECT_NE(splitByClass(labels, 0.5, 5).train, s.train);
  // A class of two keeps one item on each side even at extreme fractions.
  const std::vector<std::string> two{"x", "x"};
  EXPECT_EQ(splitByClass(two, 0.95, 1).test.size(), 1u);
  EXPECT_EQ(splitByClass(two, 0.05, 1).train.size(), 1u);
  EXPECT_THROW(splitByClass(labels, 1.0, 1), ConfigError);
}

TEST(WeightFitting, BadInputIsAnError) {
  const Synthetic s = synthetic();
  const auto per = attributeDistanceMatrices(s.sigs);
  WeightFitOptions o;
  o.factors = {1.0};
  EXPECT_THROW(fitWeights(per, s.labels, o), ConfigError);
  o = {};
  std::vector<std::string> unique;
  for (std::size_t i = 0; i < s.labels.size(); ++i) unique.push_back(std::to_string(i) + "u");
  EXPECT_THROW(fitWeights(per, unique, o), DataError);
}

TEST(WeightsFile, RoundTripsAndRejectsBadFiles) {
  const std::filesystem::path dir = std::filesystem::path(IL_TEST_OUTPUT_DIR) / "weights_file";
  AttributeWeights w;
  w.w = {0.1, 0.2, 0.30000000000000004, 4.0, 0.0, 1.0 / 3};
  writeWeightsFile(dir / "w.json", w);
  EXPECT_EQ(readWeightsFile(dir / "w.json").w, w.w);
  writeTextAtomically(dir / "missing.json",
                      R"({"format": "il-attribute-weights", "version": 1, "weights": )"
                      R"({"dilatation": 1}})");
  try {
    readWeightsFile(dir / "missing.json");
    FAIL();
  } catch (const IoError& e) {
    EXPECT_NE(std::string(e.what()).find("/weights/tensor_magnitude is required"),
              std::string::npos)
        << e.what();
  }
  writeTextAtomically(dir / "unknown.json",
                      R"({"format": "il-attribute-weights", "version": 1, "weights": {}, "x": 1})");
  EXPECT_THROW(readWeightsFile(dir / "unknown.json"), IoError);
  EXPECT_THROW(readWeightsFile(dir / "absent.json"), IoError);
  EXPECT_EQ(parseWeightSpec("vorticity=3", "--weights", w).w[3], 3.0);
  EXPECT_EQ(parseWeightSpec("vorticity=3", "--weights", w).w[0], 0.1);
  EXPECT_THROW(parseWeightSpec("vorticity=-1", "--weights"), ConfigError);
  EXPECT_THROW(parseWeightSpec("swirl=1", "--weights"), ConfigError);
}

}  // namespace
}  // namespace il::analysis
