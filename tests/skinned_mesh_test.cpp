#include "il/drivers/skinned_mesh.h"

#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <cmath>

#include "il/core/error.h"
#include "il/core/random.h"
#include "skinning_test_util.h"

using namespace il;
using namespace il::drivers;

namespace {

using il::testing::kPi;

/// A strip along x from 0 to 3 (rings of 4 vertices) with a 3-joint chain at x = 0, 1, 2;
/// vertices blend the two joints around them with smooth weights, so most vertices have two
/// influences. Joint 2 (the tip) is a leaf.
SkinnedModel strip() {
  const int rings = 31;
  // Ring corners (x, ±0.1, ±0.1) starting at (x, 0.1, 0.1): the tip test below relies on it.
  SkinnedModel m = il::testing::tubeModel(
      "strip", rings, [](int r) { return Vec3f(3.f * r / (rings - 1), 0, 0); }, Vec3f(0, -0.1f, 0),
      Vec3f(0, 0, -0.1f));
  for (int j = 0; j < 3; ++j) {
    // (std::string("j") += ...: "j" + to_string trips GCC 12's false -Wrestrict here)
    Joint joint{std::string("j") += std::to_string(j), j - 1, {}, Affine3f::Identity()};
    joint.bind_local.translation = Vec3f(j == 0 ? 0.f : 1.f, 0, 0);
    m.skeleton.joints.push_back(joint);
  }
  setInverseBindFromBindPose(m.skeleton);
  for (const Vec3f& v : m.bind_mesh.vertices) {
    const float x = v.x();
    const std::uint32_t j0 = std::min(2u, static_cast<std::uint32_t>(x));
    const float f = x - j0;
    if (j0 == 2 || f == 0.f) {
      m.skin.addRigidVertex(j0);
    } else {
      const std::uint32_t js[2] = {j0, j0 + 1};
      const float ws[2] = {3.f * (1.f - f), 3.f * f};  // not normalised on purpose
      m.skin.addVertex(js, ws);
    }
  }
  normalizeSkinWeights(m.skin, m.source);
  return m;
}

std::vector<Vec3f> skin(const SkinnedModel& m, const std::vector<JointPose>& local) {
  std::vector<Vec3f> out(m.bind_mesh.vertexCount());
  skinVertices(m, skinningMatrices(m.skeleton, globalPose(m.skeleton, local)), out);
  return out;
}

}  // namespace

TEST(SkinnedMesh, BindPoseReproducesBindMesh) {
  SkinnedModel m = strip();
  // A rotated, translated, scaled root makes the inverse bind matrices non-trivial.
  m.skeleton.joints[0].bind_local.rotation =
      Quatf(Eigen::AngleAxisf(0.7f, Vec3f(1, 2, 3).normalized()));
  m.skeleton.joints[0].bind_local.translation = Vec3f(5, -2, 1);
  m.skeleton.joints[1].bind_local.scale = Vec3f(1.5f, 1.f, 0.5f);
  setInverseBindFromBindPose(m.skeleton);
  ASSERT_NO_THROW(m.validate());
  const std::vector<Vec3f> out = skin(m, bindLocalPose(m.skeleton));
  for (std::size_t v = 0; v < out.size(); ++v) {
    const Vec3f& x = m.bind_mesh.vertices[v];
    // a few float ulps of the coordinates after composing and inverting three matrices
    EXPECT_LE((out[v] - x).norm(), 4e-6f * (1.f + x.norm())) << "vertex " << v;
  }
  const TriangleMesh posed = poseMesh(m, kBindPose, 0.0);
  EXPECT_EQ(posed.vertices, out);
  EXPECT_EQ(posed.triangles, m.bind_mesh.triangles);
}

TEST(SkinnedMesh, RotatingOneJointMovesExactlyItsVertices) {
  const SkinnedModel m = strip();
  const std::vector<Vec3f> rest = skin(m, bindLocalPose(m.skeleton));
  std::vector<JointPose> local = bindLocalPose(m.skeleton);
  local[2].rotation = Quatf(Eigen::AngleAxisf(kPi / 3, Vec3f::UnitZ()));
  const std::vector<Vec3f> bent = skin(m, local);

  std::size_t moved = 0;
  for (std::size_t v = 0; v < rest.size(); ++v) {
    bool weighted = false;
    for (std::uint32_t k = m.skin.offsets[v]; k < m.skin.offsets[v + 1]; ++k) {
      weighted = weighted || m.skin.joints[k] == 2;
    }
    if (weighted) {
      // every vertex bound to the tip lies beyond its pivot at x = 2 (or on it, weight < 1)
      EXPECT_GT((bent[v] - rest[v]).norm(), 1e-4f) << "vertex " << v;
      ++moved;
    } else {
      EXPECT_EQ(bent[v], rest[v]) << "vertex " << v << " is not bound to joint 2 but moved";
    }
  }
  EXPECT_GT(moved, 40u);
  // A tip vertex rigidly bound to joint 2 turns about the pivot (2, 0, 0) by exactly 60 deg.
  const std::size_t tip = m.bind_mesh.vertexCount() - 4;  // (3, 0.1, 0.1)
  const Vec3f expected =
      Vec3f(2, 0, 0) + Eigen::AngleAxisf(kPi / 3, Vec3f::UnitZ()) * Vec3f(1, 0.1f, 0.1f);
  EXPECT_LE((bent[tip] - expected).norm(), 1e-5f);
}

TEST(SkinnedMesh, TwoJointBlendMatchesHandComputation) {
  SkinnedModel m;
  m.source = "blend";
  m.bind_mesh.vertices = {Vec3f(1, 0, 0), Vec3f(0, 1, 0), Vec3f(0, 0, 1)};
  m.bind_mesh.triangles = {{0, 1, 2}};
  m.skeleton.joints.push_back({"a", -1, {}, Affine3f::Identity()});
  m.skeleton.joints.push_back({"b", -1, {}, Affine3f::Identity()});
  const std::uint32_t js[2] = {0, 1};
  const float w0[2] = {0.5f, 0.5f}, w1[2] = {0.25f, 0.75f};
  m.skin.addVertex(js, w0);
  m.skin.addVertex(js, w1);
  m.skin.addRigidVertex(1);
  ASSERT_NO_THROW(m.validate());

  std::vector<JointPose> local = bindLocalPose(m.skeleton);
  local[1].rotation = Quatf(Eigen::AngleAxisf(kPi / 2, Vec3f::UnitZ()));
  local[1].translation = Vec3f(0, 0, 2);
  const std::vector<Vec3f> out = skin(m, local);
  // joint b maps (x,y,z) -> (-y, x, z + 2)
  // v0 = 0.5 (1,0,0) + 0.5 (0,1,2) = (0.5, 0.5, 1)
  EXPECT_LE((out[0] - Vec3f(0.5f, 0.5f, 1.f)).norm(), 1e-6f);
  // v1 = 0.25 (0,1,0) + 0.75 (-1,0,2) = (-0.75, 0.25, 1.5)
  EXPECT_LE((out[1] - Vec3f(-0.75f, 0.25f, 1.5f)).norm(), 1e-6f);
  // v2 = (0, 0, 3)
  EXPECT_LE((out[2] - Vec3f(0, 0, 3)).norm(), 1e-6f);

  const std::uint32_t subset[2] = {2, 0};
  std::vector<Vec3f> sub(2);
  skinVertexSubset(m, skinningMatrices(m.skeleton, globalPose(m.skeleton, local)), subset, sub);
  EXPECT_EQ(sub[0], out[2]);
  EXPECT_EQ(sub[1], out[0]);
}

TEST(SkinWeights, NormalisedAndValidated) {
  const SkinnedModel m = strip();
  for (std::size_t v = 0; v < m.skin.vertexCount(); ++v) {
    double sum = 0;
    for (std::uint32_t k = m.skin.offsets[v]; k < m.skin.offsets[v + 1]; ++k)
      sum += m.skin.weights[k];
    EXPECT_NEAR(sum, 1.0, 1e-6) << "vertex " << v;
  }

  SkinWeights w;
  const std::uint32_t js[3] = {0, 1, 2};
  const float ws[3] = {2.f, 0.f, 6.f};
  w.addVertex(js, ws);
  EXPECT_THROW(w.validate(1, 3, "w"), DataError);  // sums to 8
  normalizeSkinWeights(w, "w");
  ASSERT_EQ(w.joints.size(), 2u);  // the zero weight is dropped
  EXPECT_FLOAT_EQ(w.weights[0], 0.25f);
  EXPECT_FLOAT_EQ(w.weights[1], 0.75f);
  EXPECT_NO_THROW(w.validate(1, 3, "w"));
  EXPECT_THROW(w.validate(2, 3, "w"), DataError);  // wrong vertex count
  EXPECT_THROW(w.validate(1, 2, "w"), DataError);  // joint 2 out of range

  SkinWeights unbound;
  const float zero[1] = {0.f};
  unbound.addVertex(std::span<const std::uint32_t>(js, 1), zero);
  EXPECT_THROW(normalizeSkinWeights(unbound, "u"), DataError);
  SkinWeights empty;
  empty.addVertex({}, {});
  EXPECT_THROW(empty.validate(1, 3, "e"), DataError);
}

TEST(SkinnedMesh, SameResultAtAnyThreadCount) {
  // A bigger random model so that TBB really splits the range.
  SkinnedModel m = strip();
  Rng rng(7);
  TriangleMesh big;
  SkinWeights w;
  for (int copy = 0; copy < 200; ++copy) {
    TriangleMesh part = m.bind_mesh;
    for (Vec3f& v : part.vertices) v += Vec3f(0, rng.uniform(-1, 1), rng.uniform(-1, 1));
    big.append(part);
  }
  for (std::size_t v = 0; v < big.vertexCount(); ++v) {
    const std::uint32_t js[3] = {0, 1, 2};
    const float ws[3] = {float(rng.uniform()), float(rng.uniform()), float(rng.uniform())};
    w.addVertex(js, ws);
  }
  normalizeSkinWeights(w, "big");
  m.bind_mesh = big;
  m.skin = w;
  std::vector<JointPose> local = bindLocalPose(m.skeleton);
  local[1].rotation = Quatf(Eigen::AngleAxisf(0.4f, Vec3f::UnitY()));
  std::vector<Vec3f> one, many;
  {
    tbb::global_control limit(tbb::global_control::max_allowed_parallelism, 1);
    one = skin(m, local);
  }
  many = skin(m, local);
  EXPECT_EQ(one, many);
}

TEST(SkinnedModel, SelectClipByNameOrIndex) {
  SkinnedModel m = strip();
  EXPECT_THROW(selectClip(m, "", 0, "/drivers/0/clip"), ConfigError);  // no clips at all
  m.clips.push_back({"walk", 1.0, {}});
  m.clips.push_back({"sit", 2.0, {}});
  EXPECT_EQ(selectClip(m, "sit", 0, "/c"), 1u);
  EXPECT_EQ(selectClip(m, "", 1, "/c"), 1u);
  EXPECT_EQ(selectClip(m, "", 0, "/c"), 0u);
  EXPECT_THROW(selectClip(m, "", 2, "/c"), ConfigError);
  try {
    selectClip(m, "run", 0, "/drivers/0/clip");
    FAIL() << "unknown clip accepted";
  } catch (const ConfigError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("/drivers/0/clip"), std::string::npos) << msg;
    EXPECT_NE(msg.find("run"), std::string::npos) << msg;
    EXPECT_NE(msg.find("'walk'"), std::string::npos) << msg;
    EXPECT_NE(msg.find("'sit'"), std::string::npos) << msg;
  }
  EXPECT_THROW(poseMesh(m, 5, 0.0), ConfigError);
}
