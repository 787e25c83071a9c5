#include <gtest/gtest.h>

#include <cstring>
#include <vector>

#include "il/core/random.h"
#include "il/sph/dfsph_pair_sums.h"

namespace il::sph::detail {
namespace {

// Random particles with neighbour rows of every length from 0 to 40 (full groups of eight,
// leftover couples and a last single pair all occur).
struct RandomPairs {
  std::vector<Vec4f> x, v;
  std::vector<float> volumes, stiffness, gradScale;
  std::vector<std::uint32_t> offsets{0}, indices;

  explicit RandomPairs(std::uint64_t seed) {
    Rng rng(seed);
    const std::size_t n = 300;
    auto u = [&](double lo, double hi) { return float(rng.uniform(lo, hi)); };
    for (std::size_t i = 0; i < n; ++i) {
      x.push_back(Vec4f(u(0, 1), u(0, 1), u(0, 1), 0));
      v.push_back(Vec4f(u(-2, 2), u(-2, 2), u(-2, 2), 0));
      volumes.push_back(u(1e-6, 2e-6));
      stiffness.push_back(u(-1e-3, 1e-3));
    }
    for (std::size_t i = 0; i < n; ++i) {
      const std::uint32_t count = std::uint32_t(i % 41);
      for (std::uint32_t k = 0; k < count; ++k) {
        indices.push_back(std::uint32_t(rng.uniform(0, double(n - 1))));
        gradScale.push_back(u(-3e5, 0));
      }
      offsets.push_back(std::uint32_t(indices.size()));
    }
  }
  DfsphPairArrays arrays() const {
    return {indices.data(), gradScale.data(), volumes.data(), x.data(), v.data()};
  }
};

bool sameBits(const Vec4f& a, const Vec4f& b) {
  return std::memcmp(a.data(), b.data(), 16) == 0;
}

TEST(DfsphPairSums, PortableSumsMatchPlainLoops) {
  // Independent truth: the sums written as textbook loops in double precision.
  const RandomPairs p(3);
  for (std::size_t i = 0; i + 1 < p.offsets.size(); ++i) {
    Eigen::Vector4d rate = Eigen::Vector4d::Zero(), stiff = Eigen::Vector4d::Zero();
    for (std::uint32_t k = p.offsets[i]; k < p.offsets[i + 1]; ++k) {
      const std::uint32_t j = p.indices[k];
      const Eigen::Vector4d dx = (p.x[i] - p.x[j]).cast<double>();
      const Eigen::Vector4d dv = (p.v[i] - p.v[j]).cast<double>();
      rate += double(p.volumes[j]) * double(p.gradScale[k]) * dv.cwiseProduct(dx);
      stiff += double(p.volumes[j]) * double(p.stiffness[i] + p.stiffness[j]) *
               double(p.gradScale[k]) * dx;
    }
    const Vec4f r =
        densityRateSumPortable(p.arrays(), p.offsets[i], p.offsets[i + 1], p.x[i], p.v[i]);
    const Vec4f s = stiffnessSumPortable(p.arrays(), p.stiffness.data(), p.offsets[i],
                                         p.offsets[i + 1], p.x[i], p.stiffness[i]);
    for (int c = 0; c < 4; ++c) {
      EXPECT_NEAR(r[c], rate[c], 1e-4 * (1 + std::abs(rate[c]))) << "particle " << i;
      EXPECT_NEAR(s[c], stiff[c], 1e-4 * (1e-6 + std::abs(stiff[c]))) << "particle " << i;
    }
  }
}

TEST(DfsphPairSums, Avx2SumsEqualPortableBitForBit) {
#if IL_DFSPH_AVX2
  for (std::uint64_t seed : {1u, 2u}) {
    const RandomPairs p(seed);
    for (std::size_t i = 0; i + 1 < p.offsets.size(); ++i) {
      const std::uint32_t b = p.offsets[i], e = p.offsets[i + 1];
      EXPECT_TRUE(sameBits(densityRateSumAvx2(p.arrays(), b, e, p.x[i], p.v[i]),
                           densityRateSumPortable(p.arrays(), b, e, p.x[i], p.v[i])))
          << "density rate, row of " << e - b << " pairs";
      EXPECT_TRUE(sameBits(
          stiffnessSumAvx2(p.arrays(), p.stiffness.data(), b, e, p.x[i], p.stiffness[i]),
          stiffnessSumPortable(p.arrays(), p.stiffness.data(), b, e, p.x[i], p.stiffness[i])))
          << "stiffness, row of " << e - b << " pairs";
    }
  }
#else
  GTEST_SKIP() << "built without AVX2";
#endif
}

}  // namespace
}  // namespace il::sph::detail
