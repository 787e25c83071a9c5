#include "il/landscape/signature.h"

#include <gtest/gtest.h>

#include <cmath>

#include "il/core/error.h"
#include "landscape_test_util.h"

namespace il::landscape {
namespace {

using il::testing::randomSignature;

TEST(Bhattacharyya, MatchesHandComputedValues) {
  EXPECT_DOUBLE_EQ(bhattacharyyaDistance({0.5, 0.5}, {0.5, 0.5}), 0.0);
  EXPECT_DOUBLE_EQ(bhattacharyyaDistance({1, 0}, {0, 1}), 1.0);
  // BC = sqrt(0.25*0.75) + sqrt(0.75*0.25) = 0.8660254; D = sqrt(1 - BC).
  EXPECT_NEAR(bhattacharyyaDistance({0.25, 0.75}, {0.75, 0.25}),
              std::sqrt(1.0 - 2.0 * std::sqrt(0.1875)), 1e-15);
  EXPECT_DOUBLE_EQ(bhattacharyyaDistance({0, 0}, {0, 0}), 0.0);
  EXPECT_DOUBLE_EQ(bhattacharyyaDistance({0, 0}, {0.3, 0.7}), 1.0);
}

TEST(Distance, IsZeroOnItselfAndSymmetric) {
  const Signature a = randomSignature(1), b = randomSignature(2);
  EXPECT_EQ(distance(a, a), 0.0);
  EXPECT_EQ(distance(a, b), distance(b, a));
  EXPECT_GT(distance(a, b), 0.0);
  EXPECT_EQ(distance(a, b, {}, 0), distance(b, a, {}, 0));
}

TEST(MergeBins, SumsAdjacentBinsIntoAValidSignature) {
  const Signature a = randomSignature(5);
  ASSERT_EQ(a.settings.bins % 4, 0);
  const Signature m = mergeBins(a, 4);
  EXPECT_EQ(m.settings.bins, a.settings.bins / 4);
  EXPECT_NO_THROW(validateSignature(m, "merged"));
  for (std::size_t s = 0; s < a.spans.size(); ++s) {
    for (int at = 0; at < kAttributeCount; ++at) {
      const auto& fine = a.spans[s].histograms[at];
      const auto& coarse = m.spans[s].histograms[at];
      ASSERT_EQ(coarse.size(), fine.size() / 4);
      for (std::size_t b = 0; b < coarse.size(); ++b) {
        EXPECT_NEAR(coarse[b], fine[4 * b] + fine[4 * b + 1] + fine[4 * b + 2] + fine[4 * b + 3],
                    1e-15);
      }
    }
  }
  EXPECT_EQ(distance(mergeBins(a, 1), a), 0.0);
  EXPECT_THROW(mergeBins(a, 0), ConfigError);
  EXPECT_THROW(mergeBins(a, a.settings.bins + 1), ConfigError);
}

TEST(Distance, IsTheWeightedMeanOfAttributeDistances) {
  const Signature a = randomSignature(3), b = randomSignature(4);
  AttributeWeights w;
  w.w = {0, 0, 0, 0, 0, 6};  // orientation only: d = 6 * D_B / 6
  EXPECT_NEAR(distance(a, b, w),
              bhattacharyyaDistance(a.full().histograms[5], b.full().histograms[5]), 1e-15);
}

TEST(Distance, DifferentSettingsAreAnErrorNamingTheSetting) {
  const Signature a = randomSignature(1);
  auto expectNames = [&](Signature b, const std::string& setting) {
    try {
      distance(a, b);
      FAIL() << "expected IncompatibleError for " << setting;
    } catch (const IncompatibleError& e) {
      EXPECT_NE(std::string(e.what()).find(setting), std::string::npos) << e.what();
    }
  };
  Signature b = randomSignature(2);
  b.settings.field_resolution = 16;
  expectNames(b, "field_resolution");
  b = randomSignature(2);
  b.settings.field_mode = FieldMode::Normalized;
  expectNames(b, "field_mode");
  b = randomSignature(2);
  b.settings.scales[3] = 2.0;
  expectNames(b, "scales.vorticity");
  b = randomSignature(2);
  b.settings.capture_dt_seconds = 0.05;
  expectNames(b, "capture_dt_seconds");
  expectNames(randomSignature(2, 16), "bins");
}

TEST(Distance, RejectsBadSpanAndWeights) {
  const Signature a = randomSignature(1);
  EXPECT_THROW(distance(a, a, {}, 2), ConfigError);
  AttributeWeights w;
  w.w[1] = -1;
  EXPECT_THROW(distance(a, a, w), ConfigError);
  w.w = {0, 0, 0, 0, 0, 0};
  EXPECT_THROW(distance(a, a, w), ConfigError);
}

TEST(Attribute, NamesRoundTrip) {
  for (int i = 0; i < kAttributeCount; ++i) {
    EXPECT_EQ(static_cast<int>(attributeFromName(attributeName(Attribute(i)))), i);
  }
  EXPECT_THROW(attributeFromName("speed"), ConfigError);
  EXPECT_EQ(fieldModeFromName("normalized"), FieldMode::Normalized);
  EXPECT_THROW(fieldModeFromName("fast"), ConfigError);
}

}  // namespace
}  // namespace il::landscape
