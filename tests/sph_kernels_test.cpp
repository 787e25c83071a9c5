#include <gtest/gtest.h>

#include "il/core/error.h"
#include "il/sph/kernels.h"

namespace il::sph {
namespace {

// Midpoint rule over a lattice of spacing h/40 covering the support.
template <class K>
double latticeIntegral(const K& k) {
  const float h = k.supportRadius();
  const int n = 40;
  const double d = h / n;
  double sum = 0;
  for (int z = -n; z < n; ++z)
    for (int y = -n; y < n; ++y)
      for (int x = -n; x < n; ++x)
        sum += k.W(Vec3f(float((x + 0.5) * d), float((y + 0.5) * d), float((z + 0.5) * d)));
  return sum * d * d * d;
}

template <class K>
void expectGradientMatchesFiniteDifferences(const K& k) {
  const float h = k.supportRadius();
  const float eps = 1e-3f * h;
  for (const Vec3f& dir : {Vec3f(1, 0, 0), Vec3f(0.3f, -0.5f, 0.8f), Vec3f(-1, 2, 0.5f)}) {
    for (float q : {0.1f, 0.3f, 0.5f, 0.7f, 0.9f}) {
      const Vec3f r = dir.normalized() * (q * h);
      const Vec3f g = k.gradW(r);
      for (int c = 0; c < 3; ++c) {
        Vec3f e = Vec3f::Zero();
        e[c] = eps;
        const float fd = (k.W(r + e) - k.W(r - e)) / (2 * eps);
        EXPECT_NEAR(g[c], fd, 2e-3f * k.W0() / h + 1e-3f * std::abs(fd))
            << "q=" << q << " component " << c;
      }
    }
  }
}

TEST(CubicSplineKernel, IntegratesToOne) {
  EXPECT_NEAR(latticeIntegral(CubicSplineKernel(0.1f)), 1.0, 1e-3);
}

TEST(WendlandC2Kernel, IntegratesToOne) {
  EXPECT_NEAR(latticeIntegral(WendlandC2Kernel(0.1f)), 1.0, 1e-3);
}

TEST(CubicSplineKernel, GradientMatchesFiniteDifferences) {
  expectGradientMatchesFiniteDifferences(CubicSplineKernel(0.1f));
}

TEST(WendlandC2Kernel, GradientMatchesFiniteDifferences) {
  expectGradientMatchesFiniteDifferences(WendlandC2Kernel(0.1f));
}

TEST(Kernels, CompactSupportAndPositivity) {
  const CubicSplineKernel c(0.2f);
  const WendlandC2Kernel w(0.2f);
  for (float r : {0.2f, 0.2001f, 0.3f, 10.f}) {
    EXPECT_EQ(c.W(r), 0.f);
    EXPECT_EQ(w.W(r), 0.f);
    EXPECT_TRUE(c.gradW(Vec3f(r, 0, 0)).isZero());
    EXPECT_TRUE(w.gradW(Vec3f(0, r, 0)).isZero());
  }
  for (float r : {0.f, 0.05f, 0.1f, 0.19f}) {
    EXPECT_GT(c.W(r), 0.f);
    EXPECT_GT(w.W(r), 0.f);
  }
  EXPECT_FLOAT_EQ(c.W(0.f), c.W0());
  EXPECT_FLOAT_EQ(w.W(0.f), w.W0());
  EXPECT_TRUE(c.gradW(Vec3f::Zero()).isZero());
  EXPECT_TRUE(w.gradW(Vec3f::Zero()).isZero());
}

TEST(Kernel, RuntimeChoiceMatchesTypedKernels) {
  const Kernel k("wendland_c2", 0.1f);
  const WendlandC2Kernel w(0.1f);
  EXPECT_FLOAT_EQ(k.W(0.03f), w.W(0.03f));
  EXPECT_TRUE(k.gradW(Vec3f(0.01f, 0.02f, 0.f)).isApprox(w.gradW(Vec3f(0.01f, 0.02f, 0.f))));
  EXPECT_THROW(Kernel("poly6", 0.1f), ConfigError);
  EXPECT_THROW(Kernel("cubic_spline", -1.f), ConfigError);
}

}  // namespace
}  // namespace il::sph
