#include "il/drivers/skinned_driver.h"

#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <cmath>
#include <utility>
#include <vector>

#include "il/core/error.h"
#include "skinning_test_util.h"

using namespace il;
using namespace il::drivers;

namespace {

using il::testing::kPi;

/// A box [-0.5,0.5]^2 x [0,2] made of two stacked cubes (12 vertices), lower half on joint
/// "base" at the origin, upper half on joint "top" (child of base, at z = 1). Clips:
/// 0 "turn": top turns about z by 90 deg in 1 s (slerp: constant angular velocity);
/// 1 "slide": base translates by (1, 2, 3) in 1 s; 2 "still": constant keys.
SkinnedModel boxModel() {
  SkinnedModel m = il::testing::tubeModel(
      "box", 3, [](int level) { return Vec3f(0, 0, static_cast<float>(level)); }, Vec3f(0.5f, 0, 0),
      Vec3f(0, 0.5f, 0));
  m.bind_mesh.triangles.push_back({0, 2, 1});
  m.bind_mesh.triangles.push_back({0, 3, 2});
  m.bind_mesh.triangles.push_back({8, 9, 10});
  m.bind_mesh.triangles.push_back({8, 10, 11});

  m.skeleton.joints.push_back({"base", -1, {}, Affine3f::Identity()});
  Joint top{"top", 0, {}, Affine3f::Identity()};
  top.bind_local.translation = Vec3f(0, 0, 1);
  m.skeleton.joints.push_back(top);
  setInverseBindFromBindPose(m.skeleton);
  // The seam ring at z = 1 (vertices 4..7) blends both joints evenly.
  for (std::size_t v = 0; v < m.bind_mesh.vertexCount(); ++v) {
    if (v < 4) {
      m.skin.addRigidVertex(0);
    } else if (v < 8) {
      const std::uint32_t js[2] = {0, 1};
      const float ws[2] = {0.5f, 0.5f};
      m.skin.addVertex(js, ws);
    } else {
      m.skin.addRigidVertex(1);
    }
  }

  AnimationClip turn{"turn", 1.0, {}};
  JointChannel c;
  c.joint = 1;
  c.rotation_keys = {{0.0, Quatf::Identity()},
                     {1.0, Quatf(Eigen::AngleAxisf(kPi / 2, Vec3f::UnitZ()))}};
  turn.channels.push_back(c);
  AnimationClip slide{"slide", 1.0, {}};
  JointChannel s;
  s.joint = 0;
  s.translation_keys = {{0.0, Vec3f::Zero()}, {1.0, Vec3f(1, 2, 3)}};
  slide.channels.push_back(s);
  AnimationClip still{"still", 1.0, {}};
  JointChannel k;
  k.joint = 1;
  k.translation_keys = {{0.0, Vec3f(0, 0, 1)}, {1.0, Vec3f(0, 0, 1)}};
  k.rotation_keys = {{0.0, Quatf(Eigen::AngleAxisf(0.3f, Vec3f::UnitX()))},
                     {1.0, Quatf(Eigen::AngleAxisf(0.3f, Vec3f::UnitX()))}};
  still.channels.push_back(k);
  m.clips = {turn, slide, still};
  return m;
}

SkinnedDriverSettings settingsFor(const std::string& clip, double speed = 1.0) {
  SkinnedDriverSettings s;
  s.clip = clip;
  s.speed_factor = speed;
  s.particle_count = 300;
  s.seed = 3;
  return s;
}

/// Advances in steps of 1/32 s (exact in binary, so that range ends are hit exactly).
void advanceBy(MotionDriver& d, double seconds, double step = 1.0 / 32) {
  const int n = static_cast<int>(std::lround(seconds / step));
  for (int i = 0; i < n; ++i) d.advance(step);
}

}  // namespace

TEST(SkinnedMeshDriver, TwiceTheSpeedGivesTwiceTheVelocity) {
  SkinnedMeshDriver slow(boxModel(), settingsFor("turn", 1.0));
  SkinnedMeshDriver fast(boxModel(), settingsFor("turn", 2.0));
  advanceBy(slow, 0.5);
  advanceBy(fast, 0.25);
  ASSERT_NEAR(slow.animationTimeSeconds(), 0.5, 1e-12);
  ASSERT_NEAR(fast.animationTimeSeconds(), 0.5, 1e-12);
  const ParticleView a = slow.particles(), b = fast.particles();
  ASSERT_EQ(a.size(), b.size());
  std::size_t moving = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_LE((a.positions[i] - b.positions[i]).norm(), 1e-6f);
    EXPECT_LE((b.velocities[i] - 2.f * a.velocities[i]).norm(),
              1e-4f * (1.f + a.velocities[i].norm()));
    if (a.velocities[i].norm() > 0.1f) ++moving;
  }
  EXPECT_GT(moving, a.size() / 4);
}

TEST(SkinnedMeshDriver, VelocityIsTheRigidBodyVelocityOfTheTurningTop) {
  // Points bound only to "top" turn about the z axis at pi/2 rad/s: v = omega x x exactly.
  SkinnedDriverSettings s = settingsFor("turn");
  const Affine3f placement =
      Eigen::Translation3f(3, 0, 0) * Eigen::AngleAxisf(0.4f, Vec3f::UnitX());
  s.world_from_model = placement;
  SkinnedMeshDriver d(boxModel(), s);
  advanceBy(d, 0.3);
  const Vec3f omegaWorld = placement.linear() * Vec3f(0, 0, kPi / 2);
  const Vec3f axisPoint = placement * Vec3f::Zero();
  const auto& tris = d.model().bind_mesh.triangles;
  std::size_t checked = 0;
  for (std::size_t i = 0; i < d.particles().size(); ++i) {
    const auto& t = tris[d.particleBindings()[i].triangle];
    if (t[0] < 8 || t[1] < 8 || t[2] < 8) continue;  // touches the blended seam or the base
    const Vec3f expected = omegaWorld.cross(d.particles().positions[i] - axisPoint);
    EXPECT_LE((d.particles().velocities[i] - expected).norm(), 2e-4f) << "particle " << i;
    ++checked;
  }
  EXPECT_GT(checked, 5u);
}

TEST(SkinnedMeshDriver, VelocityMatchesPositionDifferencesAndPlacement) {
  SkinnedDriverSettings s = settingsFor("slide", 4.0);
  s.world_from_model = Affine3f(Eigen::AngleAxisf(kPi / 2, Vec3f::UnitZ()));
  SkinnedMeshDriver d(boxModel(), s);
  advanceBy(d, 0.1);
  const std::vector<Vec3f> x0(d.particles().positions.begin(), d.particles().positions.end());
  const Vec3f expected = s.world_from_model.linear() * Vec3f(4, 8, 12);  // speed * (1,2,3)/s
  for (const Vec3f& v : d.particles().velocities) {
    ASSERT_LE((v - expected).norm(), 1e-3f) << v.transpose();
  }
  d.advance(0.01);
  for (std::size_t i = 0; i < x0.size(); ++i) {
    const Vec3f fd = (d.particles().positions[i] - x0[i]) / 0.01f;
    ASSERT_LE((fd - expected).norm(), 2e-3f);
  }
}

TEST(SkinnedMeshDriver, StaticClipHasZeroVelocity) {
  SkinnedMeshDriver d(boxModel(), settingsFor("still"));
  for (int k = 0; k < 10; ++k) {
    d.advance(0.05);
    for (const Vec3f& v : d.particles().velocities) ASSERT_EQ(v, Vec3f::Zero());
  }
}

TEST(SkinnedMeshDriver, IdsStableParticlesOnTheSkinnedSurface) {
  SkinnedMeshDriver d(boxModel(), settingsFor("turn"));
  const std::size_t n = d.particles().size();
  ASSERT_EQ(n, 300u);
  const std::vector<Vec3f> start(d.particles().positions.begin(), d.particles().positions.end());
  advanceBy(d, 0.6);
  ASSERT_EQ(d.particles().size(), n);
  std::size_t moved = 0;
  const TriangleMesh& posed = d.meshAtCurrentTime();
  for (std::size_t i = 0; i < n; ++i) {
    EXPECT_EQ(d.particles().ids[i], static_cast<ParticleId>(i));
    const SurfaceSample& b = d.particleBindings()[i];
    EXPECT_LE((d.particles().positions[i] - b.position(posed)).norm(), 1e-5f);
    if ((d.particles().positions[i] - start[i]).norm() > 1e-3f) ++moved;
  }
  EXPECT_GT(moved, n / 4);
}

TEST(SkinnedMeshDriver, RangeEndLoopAndFinished) {
  SkinnedDriverSettings s = settingsFor("turn", 2.0);
  s.start_seconds = 0.25;
  s.end_seconds = 0.75;
  SkinnedMeshDriver d(boxModel(), s);
  EXPECT_DOUBLE_EQ(d.animationTimeSeconds(), 0.25);
  EXPECT_FALSE(d.finished());
  for (int k = 0; k < 3; ++k) d.advance(0.0625);  // animation time 0.25 + 2 * 0.1875
  EXPECT_NEAR(d.animationTimeSeconds(), 0.625, 1e-12);
  EXPECT_FALSE(d.finished());
  d.advance(0.0625);  // 0.75: the end
  EXPECT_TRUE(d.finished());
  d.advance(0.1);
  EXPECT_NEAR(d.animationTimeSeconds(), 0.75, 1e-12);
  for (const Vec3f& v : d.particles().velocities) EXPECT_EQ(v, Vec3f::Zero());

  s.loop = true;
  SkinnedMeshDriver looping(boxModel(), s);
  for (int k = 0; k < 5; ++k) looping.advance(0.0625);  // 0.25 + 0.625 wraps to 0.375
  EXPECT_NEAR(looping.animationTimeSeconds(), 0.375, 1e-12);
  EXPECT_FALSE(looping.finished());
}

TEST(SkinnedMeshDriver, InvalidSettingsAreConfigErrors) {
  const SkinnedModel m = boxModel();
  auto expectConfig = [&](SkinnedDriverSettings s, const std::string& needle) {
    try {
      SkinnedMeshDriver d(m, s, "/drivers/1");
      ADD_FAILURE() << "accepted; expected an error naming " << needle;
    } catch (const ConfigError& e) {
      EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
    }
  };
  SkinnedDriverSettings s = settingsFor("turn");
  s.speed_factor = 0.0;
  expectConfig(s, "/drivers/1/speed_factor");
  s = settingsFor("turn");
  s.start_seconds = 0.5;
  s.end_seconds = 0.5;
  expectConfig(s, "/drivers/1/end_seconds");
  s = settingsFor("turn");
  s.end_seconds = 2.0;  // the clip is 1 s long
  expectConfig(s, "/drivers/1/end_seconds");
  s = settingsFor("dance");
  expectConfig(s, "'turn'");  // lists the clips
  s = settingsFor("");
  s.clip_index = 3;
  expectConfig(s, "/drivers/1/clip");
  s = settingsFor("turn");
  s.particle_count = 0;
  expectConfig(s, "/drivers/1/particle_count");
  s = settingsFor("turn");
  s.world_from_model = Affine3f(Eigen::Scaling(Vec3f(1, 0, 1)));
  expectConfig(s, "/drivers/1/world_from_model");
}

TEST(SkinnedMeshDriver, SameStateAtAnyThreadCount) {
  auto run = [] {
    SkinnedMeshDriver d(boxModel(), settingsFor("turn", 2.0));
    advanceBy(d, 0.25);
    const ParticleView p = d.particles();
    return std::make_pair(std::vector<Vec3f>(p.positions.begin(), p.positions.end()),
                          std::vector<Vec3f>(p.velocities.begin(), p.velocities.end()));
  };
  const auto many = run();
  tbb::global_control one(tbb::global_control::max_allowed_parallelism, 1);
  const auto single = run();
  EXPECT_EQ(many.first, single.first);
  EXPECT_EQ(many.second, single.second);
}
