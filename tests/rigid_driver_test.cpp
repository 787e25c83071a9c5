#include "il/drivers/rigid_driver.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <string>
#include <vector>

#include "il/core/error.h"

namespace il::drivers {
namespace {

/// Axis-aligned box [lo, hi] as 12 triangles.
TriangleMesh boxMesh(const Vec3f& lo, const Vec3f& hi) {
  TriangleMesh mesh;
  for (int i = 0; i < 8; ++i) {
    mesh.vertices.emplace_back(i & 1 ? hi.x() : lo.x(), i & 2 ? hi.y() : lo.y(),
                               i & 4 ? hi.z() : lo.z());
  }
  mesh.triangles = {{0, 2, 1}, {1, 2, 3}, {4, 5, 6}, {5, 7, 6}, {0, 1, 4}, {1, 5, 4},
                    {2, 6, 3}, {3, 6, 7}, {0, 4, 2}, {2, 4, 6}, {1, 3, 5}, {3, 7, 5}};
  return mesh;
}

TriangleMesh offsetBox() {
  return boxMesh(Vec3f(0.5f, -0.5f, 0.f), Vec3f(1.5f, 0.5f, 1.f));
}

RigidKeyframe key(double t, const Vec3f& translation, const Quatf& rotation = Quatf::Identity()) {
  RigidKeyframe k;
  k.time_seconds = t;
  k.translation = translation;
  k.rotation = rotation;
  return k;
}

RigidDriverSettings settingsWith(std::vector<RigidKeyframe> keys, std::size_t count = 300) {
  RigidDriverSettings s;
  s.keyframes = std::move(keys);
  s.particle_count = count;
  s.seed = 7;
  return s;
}

Quatf aroundAxis(float angle, const Vec3f& axis) {
  return Quatf(Eigen::AngleAxisf(angle, axis.normalized()));
}

/// Message of the ConfigError that validate() throws (empty if none).
std::string validationMessage(const RigidDriverSettings& s, const std::string& path) {
  try {
    s.validate(path);
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

TEST(RigidDriver, SamplesAreOnTheSurfaceWithConsecutiveIds) {
  RigidDriver driver(offsetBox(), settingsWith({key(0.0, Vec3f::Zero())}, 500));
  const ParticleView view = driver.particles();
  ASSERT_EQ(view.size(), 500u);
  ASSERT_TRUE(view.consistent());
  for (std::size_t i = 0; i < view.size(); ++i) {
    EXPECT_EQ(view.ids[i], i);
    const Vec3f& p = view.positions[i];
    // On a face of the box: one coordinate at a bound, all inside the bounds.
    const bool onFace = std::abs(p.x() - 0.5f) < 1e-5f || std::abs(p.x() - 1.5f) < 1e-5f ||
                        std::abs(p.y() + 0.5f) < 1e-5f || std::abs(p.y() - 0.5f) < 1e-5f ||
                        std::abs(p.z()) < 1e-5f || std::abs(p.z() - 1.f) < 1e-5f;
    EXPECT_TRUE(onFace) << "particle " << i;
    EXPECT_TRUE(p.x() >= 0.5f - 1e-5f && p.x() <= 1.5f + 1e-5f);
  }
}

TEST(RigidDriver, SameSeedSameSamplesOtherSeedOthers) {
  auto s = settingsWith({key(0.0, Vec3f::Zero())}, 50);
  RigidDriver a(offsetBox(), s), b(offsetBox(), s);
  s.seed = 8;
  RigidDriver c(offsetBox(), s);
  EXPECT_EQ(a.objectFramePoints(), b.objectFramePoints());
  EXPECT_NE(a.objectFramePoints(), c.objectFramePoints());
}

TEST(RigidDriver, PureTranslationHasExactVelocityAndLinearPositions) {
  const Vec3f T0(0.f, 0.f, 0.f), T1(1.f, -2.f, 3.f);
  RigidDriver driver(offsetBox(), settingsWith({key(0.0, T0), key(2.0, T1)}));
  const Vec3f expectedVelocity = (T1 - T0) / 2.f;  // (0.5, -1, 1.5): exact in binary
  driver.advance(0.5);
  const ParticleView view = driver.particles();
  const auto& body = driver.objectFramePoints();
  for (std::size_t i = 0; i < view.size(); ++i) {
    EXPECT_EQ(view.velocities[i], expectedVelocity) << "particle " << i;
    const Vec3f expected = body[i] + 0.25f * (T1 - T0);
    EXPECT_LT((view.positions[i] - expected).norm(), 1e-6f) << "particle " << i;
  }
  EXPECT_EQ(driver.linearVelocity(), expectedVelocity);
  EXPECT_EQ(driver.angularVelocity(), Vec3f::Zero());
}

TEST(RigidDriver, PureRotationAboutZHasSpeedOmegaTimesRadiusPerpendicularToRadius) {
  const double omega = std::numbers::pi / 2.0;  // a quarter turn in one second
  RigidDriver driver(offsetBox(),
                     settingsWith({key(0.0, Vec3f::Zero()),
                                   key(1.0, Vec3f::Zero(),
                                       aroundAxis(static_cast<float>(omega), Vec3f::UnitZ()))}));
  driver.advance(0.3);
  const ParticleView view = driver.particles();
  const auto& body = driver.objectFramePoints();
  const Eigen::Matrix3f Rz =
      Eigen::AngleAxisf(static_cast<float>(omega * 0.3), Vec3f::UnitZ()).toRotationMatrix();
  for (std::size_t i = 0; i < view.size(); ++i) {
    const Vec3f& p = view.positions[i];
    const Vec3f& v = view.velocities[i];
    const double radius = std::hypot(p.x(), p.y());
    EXPECT_NEAR(v.norm(), omega * radius, 1e-5 * omega * radius) << "particle " << i;
    EXPECT_NEAR(v.dot(p), 0.0, 1e-5) << "particle " << i;  // tangential
    EXPECT_NEAR(v.z(), 0.0, 1e-6) << "particle " << i;
    // Counter-clockwise about +z: v = omega * (-y, x).
    EXPECT_NEAR(v.x(), -omega * p.y(), 1e-5);
    EXPECT_NEAR(v.y(), omega * p.x(), 1e-5);
    EXPECT_LT((p - Rz * body[i]).norm(), 1e-5f);
  }
}

TEST(RigidDriver, RotationTakesTheShortestArc) {
  // A three-quarter turn keyed directly is the same rotation as a quarter turn backwards.
  const float threeQuarters = static_cast<float>(1.5 * std::numbers::pi);
  RigidDriver driver(
      offsetBox(),
      settingsWith({key(0.0, Vec3f::Zero()),
                    key(1.0, Vec3f::Zero(), aroundAxis(threeQuarters, Vec3f::UnitZ()))}));
  driver.advance(0.5);
  const Vec3f w = driver.angularVelocity();
  EXPECT_NEAR(w.z(), -std::numbers::pi / 2.0, 1e-5);
  EXPECT_NEAR(w.x(), 0.0, 1e-6);
  EXPECT_NEAR(w.y(), 0.0, 1e-6);
}

TEST(RigidDriver, AnalyticVelocityMatchesCentralDifferences) {
  const auto s =
      settingsWith({key(0.0, Vec3f(0.f, 0.f, 0.f)),
                    key(1.0, Vec3f(0.4f, 0.1f, -0.3f), aroundAxis(1.1f, Vec3f(1.f, 2.f, 0.5f))),
                    key(2.5, Vec3f(-0.2f, 0.8f, 0.2f), aroundAxis(-0.7f, Vec3f(0.3f, -1.f, 2.f)))},
                   200);
  const double h = 1e-3;
  for (const double t : {0.37, 1.61}) {
    RigidDriver before(offsetBox(), s), at(offsetBox(), s), after(offsetBox(), s);
    before.advance(t - h);
    at.advance(t);
    after.advance(t + h);
    const ParticleView vb = before.particles(), va = at.particles(), vf = after.particles();
    double worst = 0.0;
    for (std::size_t i = 0; i < va.size(); ++i) {
      const Vec3d fd =
          (vf.positions[i].cast<double>() - vb.positions[i].cast<double>()) / (2.0 * h);
      const double error = (fd - va.velocities[i].cast<double>()).norm();
      worst = std::max(worst, error / std::max(1.0, fd.norm()));
    }
    // Float positions limit the difference quotient to about 1e-4; truncation is ~1e-6.
    EXPECT_LT(worst, 5e-4) << "t = " << t;
  }
}

TEST(RigidDriver, HoldsBeforeTheFirstAndAfterTheLastKey) {
  const Vec3f T0(1.f, 0.f, 0.f), T1(0.f, 2.f, 0.f);
  const Quatf R1 = aroundAxis(0.5f, Vec3f::UnitX());
  RigidDriver driver(offsetBox(), settingsWith({key(1.0, T0), key(2.0, T1, R1)}));
  const auto& body = driver.objectFramePoints();

  auto expectPose = [&](const Vec3f& T, const Quatf& R, const char* when) {
    const ParticleView view = driver.particles();
    for (std::size_t i = 0; i < view.size(); ++i) {
      EXPECT_LT((view.positions[i] - (R * body[i] + T)).norm(), 1e-5f) << when << " " << i;
      EXPECT_EQ(view.velocities[i], Vec3f::Zero()) << when << " " << i;
    }
  };
  expectPose(T0, Quatf::Identity(), "t=0");
  EXPECT_FALSE(driver.finished());
  driver.advance(0.5);
  expectPose(T0, Quatf::Identity(), "t=0.5");
  driver.advance(1.0);  // t = 1.5: moving
  EXPECT_FALSE(driver.finished());
  EXPECT_GT(driver.particles().velocities[0].norm(), 0.1f);
  driver.advance(0.5);  // t = 2: the last key
  EXPECT_TRUE(driver.finished());
  expectPose(T1, R1, "t=2");
  driver.advance(3.0);
  EXPECT_TRUE(driver.finished());
  expectPose(T1, R1, "t=5");
}

TEST(RigidDriver, SingleKeyframeIsStaticAndFinishedAtOnce) {
  RigidDriver driver(offsetBox(), settingsWith({key(0.0, Vec3f(0.f, 0.f, 1.f))}, 10));
  EXPECT_TRUE(driver.finished());
  EXPECT_EQ(driver.kind(), "rigid");
  driver.advance(0.025);
  for (const Vec3f& v : driver.particles().velocities) EXPECT_EQ(v, Vec3f::Zero());
}

TEST(RigidDriver, MeshAtCurrentTimeFollowsThePose) {
  const Vec3f T1(0.f, 0.f, 2.f);
  RigidDriver driver(offsetBox(), settingsWith({key(0.0, Vec3f::Zero()), key(1.0, T1)}, 10));
  driver.advance(0.5);
  const TriangleMesh& mesh = driver.meshAtCurrentTime();
  ASSERT_EQ(mesh.vertexCount(), 8u);
  for (std::size_t v = 0; v < 8; ++v) {
    EXPECT_LT((mesh.vertices[v] - (driver.objectFrameMesh().vertices[v] + 0.5f * T1)).norm(),
              1e-6f);
  }
  driver.advance(0.5);
  EXPECT_NEAR(driver.meshAtCurrentTime().vertices[0].z(), 2.f, 1e-6f);
}

TEST(RigidDriverSettings, ValidationNamesTheField) {
  RigidDriverSettings s;
  EXPECT_NE(validationMessage(s, "/driver").find("/driver/keyframes"), std::string::npos);

  s = settingsWith({key(0.0, Vec3f::Zero()), key(1.0, Vec3f::Zero()), key(1.0, Vec3f::Zero())});
  EXPECT_NE(validationMessage(s, "/driver").find("/driver/keyframes/2/time_seconds"),
            std::string::npos);
  s.keyframes[2].time_seconds = 0.5;
  EXPECT_NE(validationMessage(s, "/drivers/3").find("/drivers/3/keyframes/2"), std::string::npos);
  s.keyframes[2].time_seconds = std::nan("");
  EXPECT_NE(validationMessage(s, "/driver").find("/driver/keyframes/2/time_seconds"),
            std::string::npos);

  s = settingsWith({key(0.0, Vec3f::Zero()), key(1.0, Vec3f::Zero())});
  s.keyframes[1].rotation = Quatf(0.f, 0.f, 0.f, 0.f);
  EXPECT_NE(validationMessage(s, "/driver").find("/driver/keyframes/1/rotation"),
            std::string::npos);
  s.keyframes[1].rotation = Quatf(2.f, 0.f, 0.f, 0.f);  // not unit, but normalisable: fine
  EXPECT_EQ(validationMessage(s, "/driver"), "");
  s.keyframes[0].translation.x() = INFINITY;
  EXPECT_NE(validationMessage(s, "/driver").find("/driver/keyframes/0/translation"),
            std::string::npos);

  s = settingsWith({key(0.0, Vec3f::Zero())});
  s.particle_count = 0;
  EXPECT_NE(validationMessage(s, "/driver").find("/driver/particle_count"), std::string::npos);
  EXPECT_THROW(RigidDriver(offsetBox(), s), ConfigError);
}

TEST(RigidDriver, RejectsAMeshWithoutArea) {
  TriangleMesh flat;
  flat.vertices = {Vec3f::Zero(), Vec3f::UnitX(), Vec3f(2.f, 0.f, 0.f)};
  flat.triangles = {{0, 1, 2}};
  EXPECT_THROW(RigidDriver(flat, settingsWith({key(0.0, Vec3f::Zero())})), DataError);
}

TEST(RigidDriver, NonUnitQuaternionsAreNormalised) {
  RigidDriver unit(offsetBox(),
                   settingsWith({key(0.0, Vec3f::Zero()),
                                 key(1.0, Vec3f::Zero(), aroundAxis(0.8f, Vec3f::UnitY()))}));
  Quatf scaled = aroundAxis(0.8f, Vec3f::UnitY());
  scaled.coeffs() *= 3.f;
  RigidDriver big(offsetBox(),
                  settingsWith({key(0.0, Vec3f::Zero()), key(1.0, Vec3f::Zero(), scaled)}));
  unit.advance(0.6);
  big.advance(0.6);
  for (std::size_t i = 0; i < unit.particles().size(); ++i) {
    EXPECT_LT((unit.particles().positions[i] - big.particles().positions[i]).norm(), 1e-6f);
    EXPECT_LT((unit.particles().velocities[i] - big.particles().velocities[i]).norm(), 1e-6f);
  }
}

}  // namespace
}  // namespace il::drivers
