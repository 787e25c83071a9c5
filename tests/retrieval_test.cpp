#include "il/analysis/retrieval.h"

#include <gtest/gtest.h>

#include <cmath>

#include "il/core/error.h"
#include "landscape_test_util.h"

namespace il::analysis {
using namespace il::landscape;  // the signatures and sensors analysed here
namespace {

/// Six items, classes a = {0, 1, 2} and b = {3, 4, 5}; all distances distinct.
DistanceMatrix sixItems() {
  const double v[6][6] = {{0, 1, 3, 2, 4, 5}, {1, 0, 6, 7, 2, 8}, {3, 6, 0, 9, 1, 4},
                          {2, 7, 9, 0, 3, 1}, {4, 2, 1, 3, 0, 6}, {5, 8, 4, 1, 6, 0}};
  DistanceMatrix d(6);
  for (int i = 0; i < 6; ++i)
    for (int j = 0; j < 6; ++j) d(i, j) = v[i][j];
  return d;
}
const std::vector<std::string> kLabels{"a", "a", "a", "b", "b", "b"};

// Hand computation (R = 2 relevant items per query; rank of the relevant ones in brackets):
//   q0: 1(a) 3 2(a) 4 5   -> ranks 1, 3 -> AP = (1/1 + 2/3)/2 = 5/6
//   q1: 0(a) 4 2(a) 3 5   -> ranks 1, 3 -> AP = 5/6
//   q2: 4 0(a) 5 1(a) 3   -> ranks 2, 4 -> AP = (1/2 + 2/4)/2 = 1/2
//   q3: 5(b) 0 4(b) 1 2   -> ranks 1, 3 -> AP = 5/6
//   q4: 2 1 3(b) 0 5(b)   -> ranks 3, 5 -> AP = (1/3 + 2/5)/2 = 11/30
//   q5: 3(b) 2 0 4(b) 1   -> ranks 1, 4 -> AP = (1 + 2/4)/2 = 3/4
// mAP(a) = (5/6 + 5/6 + 1/2)/3 = 13/18; mAP(b) = (5/6 + 11/30 + 3/4)/3 = 13/20;
// overall = (13/6 + 117/60)/6 = 247/360.
// Interpolated precision at recall 0.5 = max precision at recall >= 0.5:
//   q0 1, q1 1, q2 1/2, q3 1, q4 max(1/3, 2/5) = 2/5, q5 1
//   -> a: 5/6, b: 4/5, all: (1+1+0.5+1+0.4+1)/6 = 4.9/6
// at recall 1: q0 2/3, q1 2/3, q2 1/2, q3 2/3, q4 2/5, q5 1/2 -> a: 11/18, b: 47/90.
TEST(Retrieval, MatchesHandComputedValues) {
  const RetrievalEvaluation r = evaluateRetrieval(sixItems(), kLabels);
  const double ap[6] = {5.0 / 6, 5.0 / 6, 0.5, 5.0 / 6, 11.0 / 30, 0.75};
  for (int i = 0; i < 6; ++i) EXPECT_NEAR(r.average_precision[i], ap[i], 1e-15) << i;
  ASSERT_EQ(r.classes.size(), 2u);
  EXPECT_EQ(r.classes[0].label, "a");
  EXPECT_NEAR(r.classes[0].map, 13.0 / 18, 1e-15);
  EXPECT_NEAR(r.classes[1].map, 13.0 / 20, 1e-15);
  EXPECT_NEAR(r.map, 247.0 / 360, 1e-15);
  EXPECT_EQ(r.queries, 6u);
  ASSERT_EQ(r.recall_levels.size(), 11u);
  EXPECT_NEAR(r.classes[0].precision_at[5], 5.0 / 6, 1e-15);
  EXPECT_NEAR(r.classes[1].precision_at[5], 0.8, 1e-15);
  EXPECT_NEAR(r.precision_at[5], 4.9 / 6, 1e-15);
  EXPECT_NEAR(r.classes[0].precision_at[10], 11.0 / 18, 1e-15);
  EXPECT_NEAR(r.classes[1].precision_at[10], 47.0 / 90, 1e-15);
  // Recall 0 takes the best precision anywhere: 1 for every query that starts with a hit,
  // q2: max(1/2, 1/2), q4: 2/5.
  EXPECT_NEAR(r.precision_at[0], (4 + 0.5 + 0.4) / 6, 1e-15);
  EXPECT_NEAR(precisionAtRecall(r.recall_levels, r.classes[0].precision_at, 0.5), 5.0 / 6, 1e-15);
  EXPECT_NEAR(precisionAtRecall(r.recall_levels, r.classes[0].precision_at, 0.55),
              0.5 * (r.classes[0].precision_at[5] + r.classes[0].precision_at[6]), 1e-15);
}

TEST(Retrieval, RawCurveOfOneQuery) {
  const std::vector<bool> relevant{false, false, false, true, false, true};  // class b
  const QueryEvaluation q = evaluateQuery(sixItems(), 4, relevant);
  ASSERT_EQ(q.raw_curve.size(), 2u);
  EXPECT_DOUBLE_EQ(q.raw_curve[0].first, 0.5);
  EXPECT_DOUBLE_EQ(q.raw_curve[0].second, 1.0 / 3);
  EXPECT_DOUBLE_EQ(q.raw_curve[1].second, 0.4);
  EXPECT_THROW(evaluateQuery(sixItems(), 4, std::vector<bool>(6, false)), DataError);
}

TEST(Retrieval, SingletonAndUnlabelledItemsAreDistractorsOnly) {
  // Items: 0 a, 1 a, 2 c (alone), 3 "" (unlabelled). For q0 the order is 2, 3, 1: AP = 1/3.
  const DistanceMatrix d = il::testing::symmetricDistances(
      4, {{0, 1, 3}, {0, 2, 1}, {0, 3, 2}, {1, 2, 1}, {1, 3, 2}, {2, 3, 5}});
  const std::vector<std::string> labels{"a", "a", "c", ""};
  const RetrievalEvaluation r = evaluateRetrieval(d, labels);
  EXPECT_NEAR(r.average_precision[0], 1.0 / 3, 1e-15);
  EXPECT_NEAR(r.average_precision[1], 1.0 / 3, 1e-15);
  EXPECT_TRUE(std::isnan(r.average_precision[2]));
  EXPECT_TRUE(std::isnan(r.average_precision[3]));
  ASSERT_EQ(r.classes.size(), 2u);  // "" is no class
  EXPECT_EQ(r.classes[1].label, "c");
  EXPECT_EQ(r.classes[1].queries, 0u);
  EXPECT_TRUE(std::isnan(r.classes[1].map));
  EXPECT_NEAR(r.map, 1.0 / 3, 1e-15);
  EXPECT_THROW(evaluateRetrieval(d, std::vector<std::string>{"a"}), DataError);
}

TEST(Retrieval, FewerThanTwoClassesAreRefused) {
  // One class: every item relevant to every query, mAP 1 whatever the distances.
  const auto expectRefused = [](std::vector<std::string> labels, const std::string& says) {
    try {
      evaluateRetrieval(sixItems(), labels);
      ADD_FAILURE() << "no error";
    } catch (const DataError& e) {
      EXPECT_NE(std::string(e.what()).find(says), std::string::npos) << e.what();
    }
  };
  expectRefused({"a", "a", "a", "a", "a", "a"},
                "retrieval needs items of at least two labelled classes; 6 items, 0 without a "
                "label, 1 class ('a')");
  expectRefused({"", "", "", "", "", ""}, "6 items, 6 without a label, 0 classes");
  expectRefused({"a", "a", "", "", "", ""}, "4 without a label, 1 class ('a')");
  EXPECT_NO_THROW(
      evaluateRetrieval(sixItems(), std::vector<std::string>{"a", "a", "b", "", "", ""}));
}

TEST(Retrieval, NearestNeighboursBreakTiesByIndex) {
  const std::vector<double> d{0.5, 0.2, 0.0, 0.2, 0.9};
  const auto nb = nearestNeighbours(d, 3, 2);
  ASSERT_EQ(nb.size(), 3u);
  EXPECT_EQ(nb[0].index, 1u);
  EXPECT_EQ(nb[1].index, 3u);
  EXPECT_EQ(nb[2].index, 0u);
  EXPECT_DOUBLE_EQ(nb[2].distance, 0.5);
  EXPECT_EQ(nearestNeighbours(d, 10).size(), 5u);
}

TEST(Retrieval, OptionsAreValidated) {
  RetrievalOptions o;
  o.recall_levels = {0.0, 0.5, 0.4};
  EXPECT_THROW(o.validate(), ConfigError);
  o.recall_levels = {};
  EXPECT_THROW(o.validate(), ConfigError);
  o.recall_levels = {0.5, 1.5};
  EXPECT_THROW(evaluateRetrieval(sixItems(), kLabels, o), ConfigError);
}

}  // namespace
}  // namespace il::analysis
