#include "il/analysis/distance_matrix.h"

#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <cstring>

#include "il/core/error.h"
#include "landscape_test_util.h"

namespace il::analysis {
using namespace il::landscape;  // the signatures and sensors analysed here
namespace {

std::vector<Signature> randomSignatures(std::size_t n) {
  std::vector<Signature> s;
  for (std::size_t i = 0; i < n; ++i) s.push_back(il::testing::randomSignature(100 + i, 8, 3));
  return s;
}

TEST(DistanceMatrix, EveryEntryIsTheSignatureDistance) {
  const auto sigs = randomSignatures(12);
  AttributeWeights w;
  w.w = {0.5, 3.0, 0.0, 1.0, 2.0, 1.5};
  for (int span : {-1, 0, 1}) {
    const DistanceMatrix d = signatureDistanceMatrix(sigs, w, span);
    ASSERT_EQ(d.size(), sigs.size());
    for (std::size_t i = 0; i < sigs.size(); ++i) {
      EXPECT_EQ(d(i, i), 0.0);
      for (std::size_t j = 0; j < sigs.size(); ++j) {
        if (i != j) {
          EXPECT_EQ(d(i, j), distance(sigs[i], sigs[j], w, span)) << i << "," << j;
        }
      }
    }
    EXPECT_NO_THROW(d.validate());
  }
}

TEST(DistanceMatrix, BitIdenticalAtOneAndTwoThreads) {
  const auto sigs = randomSignatures(80);
  DistanceMatrix one, two;
  {
    tbb::global_control limit(tbb::global_control::max_allowed_parallelism, 1);
    one = signatureDistanceMatrix(sigs);
  }
  {
    tbb::global_control limit(tbb::global_control::max_allowed_parallelism, 2);
    two = signatureDistanceMatrix(sigs);
  }
  ASSERT_EQ(one.values().size(), two.values().size());
  EXPECT_EQ(0, std::memcmp(one.values().data(), two.values().data(),
                           one.values().size() * sizeof(double)));
}

TEST(DistanceMatrix, AttributeMatricesRecombineBitIdentically) {
  const auto sigs = randomSignatures(15);
  AttributeWeights w;
  w.w = {1.25, 0.0, 3.0, 0.5, 1.0, 2.0};
  const auto per = attributeDistanceMatrices(sigs, 1);
  for (int a = 0; a < kAttributeCount; ++a) {
    EXPECT_EQ(per[a](2, 7), bhattacharyyaDistance(sigs[2].spans[1].histograms[a],
                                                  sigs[7].spans[1].histograms[a]));
  }
  EXPECT_EQ(combineAttributeMatrices(per, w).values(),
            signatureDistanceMatrix(sigs, w, 1).values());
}

TEST(DistanceMatrix, SpanMatricesFollowPrefixes) {
  const auto sigs = randomSignatures(6);
  const auto perSpan = spanDistanceMatrices(sigs);
  ASSERT_EQ(perSpan.size(), 3u);
  for (int k = 0; k < 3; ++k) EXPECT_EQ(perSpan[k](1, 4), distance(sigs[1], sigs[4], {}, k));
}

TEST(DistanceMatrix, IncomparableItemIsNamed) {
  auto sigs = randomSignatures(4);
  sigs[2].settings.field_resolution = 16;
  const std::vector<std::string> names{"a", "b", "odd_one", "d"};
  try {
    signatureDistanceMatrix(sigs, {}, -1, names);
    FAIL() << "no exception";
  } catch (const IncompatibleError& e) {
    EXPECT_NE(std::string(e.what()).find("odd_one"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("field_resolution"), std::string::npos) << e.what();
  }
  EXPECT_THROW(signatureDistanceMatrix(randomSignatures(3), {}, 3), ConfigError);
}

TEST(DistanceMatrix, ValidateFindsBadEntries) {
  DistanceMatrix d(3);
  d(0, 1) = d(1, 0) = 0.5;
  EXPECT_NO_THROW(d.validate());
  d(2, 1) = 0.25;  // asymmetric
  EXPECT_THROW(d.validate(), DataError);
  d(1, 2) = 0.25;
  d(2, 2) = 0.1;
  EXPECT_THROW(d.validate(), DataError);
  const std::vector<std::size_t> rows{2, 0};
  const DistanceMatrix s = d.subset(rows);
  EXPECT_EQ(s(0, 0), 0.1);
  EXPECT_EQ(s(1, 0), d(0, 2));
}

}  // namespace
}  // namespace il::analysis
