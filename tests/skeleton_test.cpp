#include "il/drivers/skeleton.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>

#include "il/core/error.h"

using namespace il;
using namespace il::drivers;

namespace {

constexpr float kPi = std::numbers::pi_v<float>;

Quatf aboutZ(float radians) {
  return Quatf(Eigen::AngleAxisf(radians, Vec3f::UnitZ()));
}

/// root at the origin, child one unit along the root's x axis.
Skeleton twoJointChain() {
  Skeleton s;
  s.joints.push_back({"root", -1, {}, Affine3f::Identity()});
  Joint child{"child", 0, {}, Affine3f::Identity()};
  child.bind_local.translation = Vec3f(1, 0, 0);
  s.joints.push_back(child);
  return s;
}

}  // namespace

TEST(JointPose, MatrixIsTranslateRotateScale) {
  JointPose p;
  p.translation = Vec3f(1, 2, 3);
  p.rotation = aboutZ(kPi / 2);
  p.scale = Vec3f(2, 1, 1);
  // (1,0,0) -> scale (2,0,0) -> rotate (0,2,0) -> translate (1,4,3)
  const Vec3f x = p.parentFromJoint() * Vec3f(1, 0, 0);
  EXPECT_NEAR(x.x(), 1.f, 1e-6f);
  EXPECT_NEAR(x.y(), 4.f, 1e-6f);
  EXPECT_NEAR(x.z(), 3.f, 1e-6f);
}

TEST(Skeleton, GlobalPoseOfTwoJointChainMatchesHandComputation) {
  Skeleton s = twoJointChain();
  std::vector<JointPose> local = bindLocalPose(s);
  local[0].translation = Vec3f(1, 0, 0);
  local[0].rotation = aboutZ(kPi / 2);
  const std::vector<Affine3f> g = globalPose(s, local);
  // child origin: root maps (1,0,0) -> rotate (0,1,0) -> + (1,0,0) = (1,1,0)
  const Vec3f childOrigin = g[1].translation();
  EXPECT_NEAR(childOrigin.x(), 1.f, 1e-6f);
  EXPECT_NEAR(childOrigin.y(), 1.f, 1e-6f);
  EXPECT_NEAR(childOrigin.z(), 0.f, 1e-6f);
  // the child's x axis is the root's rotated x axis, i.e. world +y
  const Vec3f childX = g[1].linear() * Vec3f::UnitX();
  EXPECT_NEAR(childX.y(), 1.f, 1e-6f);
}

TEST(Skeleton, InverseBindFromBindPoseGivesIdentitySkinning) {
  Skeleton s = twoJointChain();
  s.joints[0].bind_local.rotation = aboutZ(0.3f);
  s.joints[0].bind_local.translation = Vec3f(0.2f, -1.f, 4.f);
  s.joints[1].bind_local.scale = Vec3f(1.f, 2.f, 0.5f);
  setInverseBindFromBindPose(s);
  const auto skin = skinningMatrices(s, globalPose(s, bindLocalPose(s)));
  for (const Affine3f& m : skin) {
    EXPECT_TRUE(m.matrix().isApprox(Eigen::Matrix4f::Identity(), 1e-6f)) << m.matrix();
  }
}

TEST(Skeleton, FindAndValidate) {
  Skeleton s = twoJointChain();
  EXPECT_EQ(s.find("child"), 1);
  EXPECT_EQ(s.find("nope"), -1);
  EXPECT_NO_THROW(s.validate("test"));

  Skeleton bad = s;
  bad.joints[0].parent = 1;  // child stored before its parent
  EXPECT_THROW(bad.validate("test"), DataError);
  bad = s;
  bad.joints[1].bind_local.translation.x() = std::numeric_limits<float>::quiet_NaN();
  EXPECT_THROW(bad.validate("test"), DataError);
  bad = s;
  bad.joints[1].bind_local.rotation.coeffs() *= 2.f;
  EXPECT_THROW(bad.validate("test"), DataError);
  EXPECT_THROW(Skeleton{}.validate("test"), DataError);
}

TEST(AnimationClip, LerpSlerpAndClampOutsideKeys) {
  Skeleton s = twoJointChain();
  AnimationClip clip{"move", 2.0, {}};
  JointChannel ch;
  ch.joint = 1;
  ch.translation_keys = {{0.5, Vec3f(0, 0, 0)}, {1.5, Vec3f(2, 0, 4)}};
  ch.rotation_keys = {{0.0, aboutZ(0.f)}, {2.0, aboutZ(kPi / 2)}};
  clip.channels.push_back(ch);
  ASSERT_NO_THROW(clip.validate(s, "test"));

  const auto mid = sampleLocalPose(s, clip, 1.0);
  EXPECT_NEAR(mid[1].translation.x(), 1.f, 1e-6f);
  EXPECT_NEAR(mid[1].translation.z(), 2.f, 1e-6f);
  EXPECT_NEAR(mid[1].rotation.angularDistance(aboutZ(kPi / 4)), 0.f, 1e-5f);
  EXPECT_EQ(mid[1].scale, Vec3f::Ones());  // empty scale track keeps bind_local
  EXPECT_EQ(mid[0].translation, s.joints[0].bind_local.translation);  // no channel

  const auto before = sampleLocalPose(s, clip, -3.0);
  EXPECT_EQ(before[1].translation, Vec3f(0, 0, 0));
  const auto after = sampleLocalPose(s, clip, 10.0);
  EXPECT_EQ(after[1].translation, Vec3f(2, 0, 4));
  EXPECT_NEAR(after[1].rotation.angularDistance(aboutZ(kPi / 2)), 0.f, 1e-6f);
}

TEST(AnimationClip, SlerpTakesShortestArc) {
  Skeleton s = twoJointChain();
  AnimationClip clip{"flip", 1.0, {}};
  JointChannel ch;
  ch.joint = 0;
  Quatf q1 = aboutZ(0.2f);
  q1.coeffs() = -q1.coeffs();  // same rotation, opposite hemisphere
  ch.rotation_keys = {{0.0, Quatf::Identity()}, {1.0, q1}};
  clip.channels.push_back(ch);
  const auto mid = sampleLocalPose(s, clip, 0.5);
  EXPECT_NEAR(mid[0].rotation.angularDistance(aboutZ(0.1f)), 0.f, 1e-5f);
}

TEST(AnimationClip, ValidateRejectsBadChannels) {
  Skeleton s = twoJointChain();
  JointChannel ok;
  ok.joint = 1;
  ok.translation_keys = {{0.0, Vec3f::Zero()}, {1.0, Vec3f::Ones()}};

  AnimationClip clip{"c", 1.0, {ok}};
  EXPECT_NO_THROW(clip.validate(s, "f.bvh"));

  AnimationClip nanKey = clip;
  nanKey.channels[0].translation_keys[1].value.y() = std::numeric_limits<float>::quiet_NaN();
  EXPECT_THROW(nanKey.validate(s, "f.bvh"), DataError);

  AnimationClip unordered = clip;
  unordered.channels[0].translation_keys[1].time_seconds = 0.0;
  EXPECT_THROW(unordered.validate(s, "f.bvh"), DataError);

  AnimationClip badJoint = clip;
  badJoint.channels[0].joint = 2;
  EXPECT_THROW(badJoint.validate(s, "f.bvh"), DataError);

  AnimationClip twice = clip;
  twice.channels.push_back(ok);
  EXPECT_THROW(twice.validate(s, "f.bvh"), DataError);

  AnimationClip zeroRot = clip;
  zeroRot.channels[0].rotation_keys = {{0.0, Quatf(0, 0, 0, 0)}};
  EXPECT_THROW(zeroRot.validate(s, "f.bvh"), DataError);

  try {
    nanKey.validate(s, "f.bvh");
  } catch (const DataError& e) {
    EXPECT_NE(std::string(e.what()).find("f.bvh"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("child"), std::string::npos) << e.what();
  }
}
