// Canonical placement into a template frame and the arrangement variants (T1/T2/T3).
#include "il/scenes/object_placement.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "il/core/error.h"
#include "il/core/mesh_probes.h"
#include "il/scenes/procedural.h"

namespace il::scenes {
namespace {

/// Bounds of `mesh` after the placement, computed the way the runner applies it.
Aabb placedBounds(TriangleMesh mesh, const TransformSpec& t) {
  mesh.transform(t.matrix());
  return mesh.bounds();
}

/// An off-centre, y-up box: 2 m along x, 3 m tall along y, 1 m along z, corner at (5, 0, 1).
TriangleMesh yUpBox() {
  return makeBox(Vec3f(2.f, 3.f, 1.f), Vec3f(6.f, 1.5f, 1.5f));
}

const Aabb kTemplate(Vec3f(-0.4f, 0.2f, 0.1f), Vec3f(0.2f, 0.6f, 0.9f));  // largest edge 0.8 (z)

TEST(ObjectPlacement, YUpOffCentreMeshLandsInTemplateFrame) {
  PlacementSettings s;
  s.up = UpAxis::Y;
  const TransformSpec t = placementTransform(yUpBox(), kTemplate, s, {});
  const Aabb b = placedBounds(yUpBox(), t);
  // Turned y-up: the 3 m edge is now vertical, largest extent 3 m -> 0.8 m, scale 0.8/3.
  EXPECT_NEAR(t.scale, 0.8 / 3.0, 1e-6);
  EXPECT_NEAR(b.sizes().z(), 0.8f, 1e-5f);
  EXPECT_NEAR(b.sizes().x(), 2.f * 0.8f / 3.f, 1e-5f);
  EXPECT_NEAR(b.sizes().y(), 1.f * 0.8f / 3.f, 1e-5f);
  EXPECT_NEAR(b.center().x(), kTemplate.center().x(), 1e-5f);
  EXPECT_NEAR(b.center().y(), kTemplate.center().y(), 1e-5f);
  EXPECT_NEAR(b.min().z(), kTemplate.min().z(), 1e-5f);
}

TEST(ObjectPlacement, XUpAndHeightFit) {
  PlacementSettings s;
  s.up = UpAxis::X;
  s.fit = FitRule::Height;
  const TransformSpec t = placementTransform(yUpBox(), kTemplate, s, {});
  const Aabb b = placedBounds(yUpBox(), t);
  // x-up: the 2 m edge is vertical and is fitted to the template's 0.8 m height.
  EXPECT_NEAR(b.sizes().z(), 0.8f, 1e-5f);
  EXPECT_NEAR(b.sizes().maxCoeff(), 3.f * 0.4f, 1e-5f);
  EXPECT_NEAR(b.min().z(), 0.1f, 1e-5f);
}

TEST(ObjectPlacement, FitNoneKeepsSize) {
  PlacementSettings s;
  s.fit = FitRule::None;
  const TransformSpec t = placementTransform(yUpBox(), kTemplate, s, {});
  const Aabb b = placedBounds(yUpBox(), t);
  EXPECT_NEAR(b.sizes().x(), 2.f, 1e-5f);
  EXPECT_NEAR(b.sizes().y(), 3.f, 1e-5f);
  EXPECT_NEAR(b.min().z(), 0.1f, 1e-5f);
}

TEST(ObjectPlacement, RotationTurnsAboutTheVerticalAxisKeepingScale) {
  PlacementSettings s;
  const TransformSpec base = placementTransform(yUpBox(), kTemplate, s, {});
  const TransformSpec turned =
      placementTransform(yUpBox(), kTemplate, s, Arrangement::parse("rot_090", "test"));
  EXPECT_DOUBLE_EQ(base.scale, turned.scale);
  const Aabb a = placedBounds(yUpBox(), base), b = placedBounds(yUpBox(), turned);
  // A quarter turn swaps the horizontal extents about the same centre and floor.
  EXPECT_NEAR(a.sizes().x(), b.sizes().y(), 1e-5f);
  EXPECT_NEAR(a.sizes().y(), b.sizes().x(), 1e-5f);
  EXPECT_NEAR(a.sizes().z(), b.sizes().z(), 1e-5f);
  EXPECT_NEAR(b.center().x(), kTemplate.center().x(), 1e-5f);
  EXPECT_NEAR(b.center().y(), kTemplate.center().y(), 1e-5f);
  EXPECT_NEAR(b.min().z(), 0.1f, 1e-5f);
}

TEST(ObjectPlacement, TiltStandsTheObjectOnTheFloorAgain) {
  PlacementSettings s;
  const TriangleMesh cube = makeBox(Vec3f(1.f, 1.f, 1.f), Vec3f(0, 0, 0.5f));
  const TransformSpec t =
      placementTransform(cube, kTemplate, s, Arrangement::parse("tilt_x_045", "test"));
  const Aabb b = placedBounds(cube, t);
  const float edge = 0.8f;  // the cube is scaled to the template's largest extent
  EXPECT_NEAR(b.min().z(), 0.1f, 1e-5f);
  EXPECT_NEAR(b.sizes().z(), edge * std::sqrt(2.f), 1e-5f);  // a 45 degree tilt about x
  EXPECT_NEAR(b.sizes().x(), edge, 1e-5f);
  EXPECT_NEAR(b.center().y(), kTemplate.center().y(), 1e-5f);
}

TEST(Arrangement, NamesRoundTripAndBadNamesAreErrors) {
  const Arrangement a = Arrangement::parse("rot_090+orbit_045", "test");
  EXPECT_EQ(a.rotate_deg, 90);
  EXPECT_EQ(a.orbit_deg, 45);
  EXPECT_EQ(a.name(), "rot_090+orbit_045");
  Arrangement b;
  b.tilt_y_deg = 5;
  EXPECT_EQ(b.name(), "tilt_y_005");
  EXPECT_EQ(Arrangement::fromKey("tilt_x_deg", 30, "t").name(), "tilt_x_030");
  EXPECT_EQ(Arrangement::parse("", "t").name(), "");
  for (const char* bad : {"rot_", "rot_360", "rot_-10", "spin_010", "rot_010+", "rot_01x"}) {
    EXPECT_THROW(Arrangement::parse(bad, "test"), ConfigError) << bad;
  }
}

TEST(OrbitDrivers, RigidKeyframesTurnAboutTheAxis) {
  DriverSpec d;
  d.type = "rigid";
  KeyframeSpec k;
  k.translate = {2.0, 1.0, 0.5};
  k.rotate_deg = {0, 0, 10};
  d.keyframes = {k};
  std::vector<DriverSpec> drivers{d};
  orbitDrivers(drivers, 90, 1.0, 1.0, "test");
  const auto& out = drivers[0].keyframes[0];
  // (2, 1) about (1, 1) by +90 degrees -> (1, 2); heights stay.
  EXPECT_NEAR(out.translate[0], 1.0, 1e-12);
  EXPECT_NEAR(out.translate[1], 2.0, 1e-12);
  EXPECT_NEAR(out.translate[2], 0.5, 1e-12);
  const Quatf q = rotationFromDegrees(out.rotate_deg);
  const Quatf expected = rotationFromDegrees({0, 0, 100});
  EXPECT_NEAR(std::abs(q.dot(expected)), 1.f, 1e-6f);
}

TEST(OrbitDrivers, NozzleAndBoxesOfAFluidDriver) {
  DriverSpec d;
  d.type = "sph";
  sph::NozzleEmitterSettings nozzle;
  nozzle.centre = Vec3d(1, 0, 2);
  nozzle.direction = Vec3d(1, 0, 0);
  d.sph.emitters.push_back(nozzle);
  sph::BoxEmitterSettings box;
  box.min = Vec3d(1, -0.1, 0);
  box.max = Vec3d(3, 0.1, 1);  // 2 x 0.2 x 1, centre (2, 0)
  d.sph.emitters.push_back(box);
  d.sph.kill_box = sph::RegionBox{Vec3d(-1, -1, 0), Vec3d(1, 1, 1)};
  std::vector<DriverSpec> drivers{d};
  orbitDrivers(drivers, 90, 0.0, 0.0, "test");
  const auto& n = std::get<sph::NozzleEmitterSettings>(drivers[0].sph.emitters[0]);
  EXPECT_TRUE(n.centre.isApprox(Vec3d(0, 1, 2), 1e-12));
  EXPECT_TRUE(n.direction.isApprox(Vec3d(0, 1, 0), 1e-12));
  const auto& b = std::get<sph::BoxEmitterSettings>(drivers[0].sph.emitters[1]);
  // Centre (2, 0) -> (0, 2); extents swap (a quarter turn keeps the volume).
  EXPECT_TRUE(b.min.isApprox(Vec3d(-0.1, 1, 0), 1e-12)) << b.min.transpose();
  EXPECT_TRUE(b.max.isApprox(Vec3d(0.1, 3, 1), 1e-12)) << b.max.transpose();
  EXPECT_NEAR(drivers[0].sph.kill_box->min.x(), -1.0, 1e-12);
  EXPECT_NEAR(drivers[0].sph.kill_box->max.y(), 1.0, 1e-12);
}

TEST(OrbitDrivers, WindTunnelAndReplayCannotOrbit) {
  DriverSpec tunnel;
  tunnel.type = "sph";
  tunnel.sph.wind_tunnel = sph::WindTunnelSettings{};
  std::vector<DriverSpec> a{tunnel};
  EXPECT_THROW(orbitDrivers(a, 45, 0, 0, "test"), ConfigError);
  EXPECT_NO_THROW(orbitDrivers(a, 0, 0, 0, "test"));
  DriverSpec replay;
  replay.type = "replay";
  std::vector<DriverSpec> b{replay};
  EXPECT_THROW(orbitDrivers(b, 90, 0, 0, "test"), ConfigError);
}

TEST(OrbitDrivers, SkinnedFileMovesAndRigActionIsRefused) {
  DriverSpec file;
  file.type = "skinned";
  file.skinned.transform.translate = {1.0, 0.0, 0.2};
  std::vector<DriverSpec> a{file};
  orbitDrivers(a, 180, 0.0, 0.0, "test");
  EXPECT_NEAR(a[0].skinned.transform.translate[0], -1.0, 1e-12);
  EXPECT_NEAR(a[0].skinned.transform.translate[2], 0.2, 1e-12);
  const Quatf q = rotationFromDegrees(a[0].skinned.transform.rotate_deg);
  EXPECT_NEAR(std::abs(q.dot(rotationFromDegrees({0, 0, 180}))), 1.f, 1e-6f);
  DriverSpec rig = file;
  rig.skinned.rig = "humanoid";
  rig.skinned.action = "sit_down";
  std::vector<DriverSpec> b{rig};
  EXPECT_THROW(orbitDrivers(b, 90, 0, 0, "test"), ConfigError);
}

// T3 for a hand: the orbit turns its approach azimuth; an explicit target turns with it.
TEST(OrbitDrivers, GraspsTurnTheirApproach) {
  DriverSpec hand;
  hand.type = "skinned";
  hand.skinned.rig = "hand";
  hand.skinned.action = "side_grasp";
  hand.skinned.from_object = true;
  hand.skinned.grasp.approach_deg = 300;
  std::vector<DriverSpec> a{hand};
  orbitDrivers(a, 120, 0.0, 0.0, "test");
  EXPECT_NEAR(a[0].skinned.grasp.approach_deg, 60.0, 1e-12);  // (300 + 120) mod 360
  hand.skinned.action = "top_grasp";
  hand.skinned.from_object = false;
  hand.skinned.grasp.target_base = {2.0, 1.0, 0.5};
  std::vector<DriverSpec> b{hand};
  orbitDrivers(b, 90, 1.0, 1.0, "test");  // about the vertical axis through (1, 1)
  EXPECT_NEAR(b[0].skinned.grasp.approach_deg, 30.0, 1e-12);
  EXPECT_NEAR(b[0].skinned.grasp.target_base[0], 1.0, 1e-12);
  EXPECT_NEAR(b[0].skinned.grasp.target_base[1], 2.0, 1e-12);
  EXPECT_NEAR(b[0].skinned.grasp.target_base[2], 0.5, 1e-12);
}

TEST(ObjectPlacement, DegreesFromRotationInvertsRotationFromDegrees) {
  const std::array<double, 3> deg{20.0, -35.0, 110.0};
  const Eigen::Matrix3d r = rotationFromDegrees(deg).cast<double>().toRotationMatrix();
  const Eigen::Matrix3d back =
      rotationFromDegrees(degreesFromRotation(r)).cast<double>().toRotationMatrix();
  EXPECT_TRUE(r.isApprox(back, 1e-6));
}

TEST(ObjectPlacement, OpeningAnchorPutsTheCavityWhereTheTemplatesWas) {
  // A mug's handle moves its bounding box's centre off the cup axis; the opening anchor keeps
  // the cavity on the template cup's cavity (here shifted to x = 0.3, y = -0.1).
  const TriangleMesh mug = builtinMesh("builtin:cup_handle?seed=1");
  TriangleMesh templ = builtinMesh("builtin:cup");
  for (Vec3f& v : templ.vertices) v += Vec3f(0.3f, -0.1f, 0.05f);
  PlacementSettings s;
  s.fit = FitRule::None;
  const auto cavity = [&](const TransformSpec& t) {
    TriangleMesh placed = mug;
    placed.transform(t.matrix());
    return findOpening(placed).value();
  };
  const TransformSpec byBounds = placementTransform(mug, templ.bounds(), s, {});
  EXPECT_GT(std::abs(cavity(byBounds).y - -0.1), 0.03);  // the handle's pull
  s.anchor = Anchor::Opening;
  const Eigen::Vector2d target = anchorPoint(templ, s.anchor);
  EXPECT_NEAR(target.x(), 0.3, 0.003);
  EXPECT_NEAR(target.y(), -0.1, 0.003);
  const TransformSpec byOpening = placementTransform(mug, templ.bounds(), s, {}, target);
  EXPECT_NEAR(cavity(byOpening).x, 0.3, 0.004);
  EXPECT_NEAR(cavity(byOpening).y, -0.1, 0.004);
  EXPECT_NEAR(placedBounds(mug, byOpening).min().z(), 0.05f, 1e-5f);
  // A turn about the vertical axis keeps the cavity in place.
  const TransformSpec turned =
      placementTransform(mug, templ.bounds(), s, Arrangement::parse("rot_090", "test"), target);
  EXPECT_NEAR(cavity(turned).x, 0.3, 0.004);
  EXPECT_NEAR(cavity(turned).y, -0.1, 0.004);
  // Without an opening the bounding box's centre goes to the target.
  const TriangleMesh box = makeBox(Vec3f(0.2f, 0.1f, 0.1f), Vec3f(5, 5, 5));
  const Aabb b = placedBounds(box, placementTransform(box, templ.bounds(), s, {}, target));
  EXPECT_NEAR(b.center().x(), 0.3f, 1e-5f);
  EXPECT_NEAR(b.center().y(), -0.1f, 1e-5f);
}

TEST(ObjectPlacement, AnchorNamesRoundTripAndBadOnesAreNamed) {
  for (const Anchor a : {Anchor::Bounds, Anchor::Opening}) {
    EXPECT_EQ(anchorFromName(anchorName(a), "x"), a);
  }
  try {
    anchorFromName("centre", "spec.json: /anchor");
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_STREQ(e.what(), "spec.json: /anchor is 'centre' (valid: bounds, opening)");
  }
}

}  // namespace
}  // namespace il::scenes
