// The light field descriptor against what it must be: the dodecahedron's rotation group,
// the Zernike moments and Fourier magnitudes of a disk (known in closed form), invariance to
// placement and scale, near invariance to rotation, and file round trips.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <set>

#include "il/analysis/light_field.h"
#include "il/core/error.h"
#include "il/scenes/procedural.h"

namespace il::analysis {
namespace {

TriangleMesh transformed(const TriangleMesh& m, const Eigen::Matrix3f& r, float s, const Vec3f& t) {
  TriangleMesh out = m;
  for (Vec3f& v : out.vertices) v = s * (r * v) + t;
  return out;
}

TEST(LightField, SixtyRotationsPermuteTheTenViews) {
  const auto& perms = lfdRotationPermutations();
  ASSERT_EQ(perms.size(), 60u);
  std::set<std::array<int, kLfdViews>> distinct(perms.begin(), perms.end());
  // 60 rotations act on 10 view pairs; only the identity fixes them all, so all 60 differ.
  EXPECT_EQ(distinct.size(), 60u);
  for (const auto& p : perms) {
    std::set<int> image(p.begin(), p.end());
    EXPECT_EQ(image.size(), std::size_t(kLfdViews));
    EXPECT_EQ(*image.begin(), 0);
  }
  // The views are unit vectors, no two equal or opposite.
  const auto& d = lfdViewDirections();
  for (int i = 0; i < kLfdViews; ++i) {
    EXPECT_NEAR(d[i].norm(), 1.0, 1e-12);
    for (int j = 0; j < i; ++j) EXPECT_LT(std::abs(d[i].dot(d[j])), 0.99);
  }
}

// A sphere's silhouette is the inscribed disk: its Zernike moment A00 is 1 (area / π) and
// every other moment of a disk with m > 0 vanishes; a disk's centroid distance is constant,
// so its Fourier magnitudes vanish too.
TEST(LightField, DiskHasTheClosedFormMoments) {
  const TriangleMesh sphere = scenes::makeSphere(1.0f, 96, 48);
  LfdOptions o;
  o.light_fields = 1;
  const LightFieldDescriptor d = computeLfd(sphere, o);
  const auto mask = lfdSilhouette(sphere, Vec3d(0, 0, 1), 256);
  double covered = 0;
  for (auto m : mask) covered += m;
  EXPECT_NEAR(covered / (256.0 * 256.0), M_PI / 4.0, 0.01);
  for (int v = 0; v < kLfdViews; ++v) {
    const float* f = d.view(0, v);
    EXPECT_NEAR(f[0], 1.0, 0.01) << "A00 of view " << v;
    // (n, m) in order: (0,0), (1,1), (2,0), (2,2), (3,1), (3,3), ...: index 1 is A11.
    EXPECT_LT(f[1], 0.01);
    EXPECT_LT(f[3], 0.01);  // A22
    for (int k = 0; k < kLfdFourier; ++k) EXPECT_LT(f[kLfdZernike + k], 0.02) << k;
  }
}

TEST(LightField, IndependentOfPlacementAndScaleNearlyOfRotation) {
  LfdOptions o;
  o.image_size = 128;
  const TriangleMesh chair = scenes::makeChair();
  const LightFieldDescriptor a = computeLfd(chair, o);
  const double self = lfdDistance(a, a);
  EXPECT_EQ(self, 0.0);
  const LightFieldDescriptor moved =
      computeLfd(transformed(chair, Eigen::Matrix3f::Identity(), 2.5f, Vec3f(3, -1, 7)), o);
  const LightFieldDescriptor box = computeLfd(scenes::makeBox(Vec3f(1, 0.5f, 0.3f)), o);
  const LightFieldDescriptor cup = computeLfd(scenes::makeCup(), o);
  const double apart = lfdDistance(a, box);
  EXPECT_GT(apart, 0.0);
  EXPECT_EQ(lfdDistance(a, box), lfdDistance(box, a));  // symmetric
  EXPECT_LT(lfdDistance(a, moved), 0.01 * apart);
  // An arbitrary rotation is matched by the closest of the 10 x 10 light-field pairs: much
  // nearer than another shape, not zero.
  const Eigen::Matrix3f r =
      Eigen::AngleAxisf(0.7f, Vec3f(0.3f, -0.5f, 0.8f).normalized()).toRotationMatrix();
  const double turned = lfdDistance(a, computeLfd(transformed(chair, r, 1.0f, Vec3f::Zero()), o));
  EXPECT_LT(turned, 0.5 * std::min(apart, lfdDistance(a, cup)))
      << turned << " vs " << apart << ", " << lfdDistance(a, cup);
  // A rotation of the dodecahedron itself maps the first light field onto itself: a third
  // of a turn about a vertex axis gives the same ten silhouettes, permuted.
  const Eigen::Matrix3f third =
      Eigen::AngleAxisf(float(2 * M_PI / 3), Vec3f(1, 1, 1).normalized()).toRotationMatrix();
  const double symmetric =
      lfdDistance(a, computeLfd(transformed(chair, third, 1, Vec3f::Zero()), o));
  EXPECT_LT(symmetric, 0.05 * apart) << symmetric;
}

TEST(LightField, JsonRoundTripAndIncompatibleOptions) {
  LfdOptions o;
  o.image_size = 64;
  o.light_fields = 2;
  const LightFieldDescriptor d = computeLfd(scenes::makeCylinder(0.3f, 1.0f), o);
  std::string hash;
  const LightFieldDescriptor back = lightFieldFromJson(lightFieldToJson(d, "abc"), "x.json", &hash);
  EXPECT_EQ(hash, "abc");
  EXPECT_EQ(back.features, d.features);
  EXPECT_EQ(lfdDistance(back, d), 0.0);
  LfdOptions other = o;
  other.light_fields = 3;
  EXPECT_THROW(lfdDistance(d, computeLfd(scenes::makeCylinder(0.3f, 1.0f), other)),
               IncompatibleError);
  EXPECT_THROW(lightFieldFromJson("{\"format\": \"il-d2\"}", "y.json"), IoError);
  EXPECT_THROW(computeLfd(TriangleMesh{}, o), DataError);
  o.image_size = 8;
  EXPECT_THROW(o.validate(), ConfigError);
}

}  // namespace
}  // namespace il::analysis
