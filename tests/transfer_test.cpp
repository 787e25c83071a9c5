// Interaction transfer: drivers moved by a shift, rig placements frozen, and the transfer
// point of a correspondence, against answers known by construction.
#include "il/scenes/transfer.h"

#include <gtest/gtest.h>

#include "il/core/error.h"
#include "il/landscape/signature_io.h"
#include "il/scenes/object_placement.h"
#include "il/scenes/procedural.h"
#include "il/scenes/runner.h"

namespace il::scenes {
namespace {

TEST(ShiftDrivers, MovesKeyframesFluidSourcesAndRigPlacements) {
  std::vector<DriverSpec> drivers(3);
  drivers[0].type = "rigid";
  KeyframeSpec k;
  k.translate = {1.0, 2.0, 3.0};
  k.rotate_deg = {0, 0, 30};
  drivers[0].keyframes = {k};
  drivers[1].type = "sph";
  sph::NozzleEmitterSettings nozzle;
  nozzle.centre = Vec3d(0, 0, 1);
  nozzle.direction = Vec3d(0, 0, -1);
  drivers[1].sph.emitters.push_back(nozzle);
  drivers[1].sph.kill_box = sph::RegionBox{Vec3d(-1, -1, 0), Vec3d(1, 1, 1)};
  drivers[2].type = "skinned";
  drivers[2].skinned.rig = "humanoid";
  drivers[2].skinned.action = "sit_down";
  drivers[2].skinned.sit_down.seat_xy = {0.5, -0.5};
  drivers[2].skinned.sit_down.seat_height_metres = 0.45;
  const Vec3d shift(0.1, -0.2, 0.05);
  shiftDrivers(drivers, shift, "test");
  const std::array<double, 3> expected{1.1, 1.8, 3.05};
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(drivers[0].keyframes[0].translate[i], expected[i], 1e-12);
  EXPECT_NEAR(drivers[0].keyframes[0].rotate_deg[2], 30.0, 1e-9);
  const auto& moved = std::get<sph::NozzleEmitterSettings>(drivers[1].sph.emitters[0]);
  EXPECT_TRUE(moved.centre.isApprox(Vec3d(0.1, -0.2, 1.05)));
  EXPECT_TRUE(moved.direction.isApprox(Vec3d(0, 0, -1)));
  EXPECT_TRUE(drivers[1].sph.kill_box->min.isApprox(Vec3d(-0.9, -1.2, 0.05)));
  EXPECT_NEAR(drivers[2].skinned.sit_down.seat_xy[0], 0.6, 1e-12);
  EXPECT_NEAR(drivers[2].skinned.sit_down.seat_xy[1], -0.7, 1e-12);
  EXPECT_NEAR(drivers[2].skinned.sit_down.seat_height_metres, 0.5, 1e-12);
}

TEST(ShiftDrivers, WhatCannotMoveIsNamed) {
  const auto refused = [](DriverSpec d, const std::string& expected) {
    std::vector<DriverSpec> drivers{std::move(d)};
    try {
      shiftDrivers(drivers, Vec3d(1, 0, 0), "scene.json: ");
      ADD_FAILURE() << "no error for " << expected;
    } catch (const ConfigError& e) {
      EXPECT_NE(std::string(e.what()).find(expected), std::string::npos) << e.what();
    }
  };
  DriverSpec fromObject;
  fromObject.type = "skinned";
  fromObject.skinned.rig = "humanoid";
  fromObject.skinned.action = "sit_down";
  fromObject.skinned.from_object = true;
  refused(fromObject,
          "scene.json: /drivers/0: the rig action 'sit_down' is placed from the object");
  DriverSpec tunnel;
  tunnel.type = "sph";
  tunnel.sph.wind_tunnel = sph::WindTunnelSettings{};
  refused(tunnel, "a wind tunnel cannot be moved");
  DriverSpec replay;
  replay.type = "replay";
  refused(replay, "a replay driver cannot be moved");
}

TEST(FreezeObjectPlacements, AFrozenSceneRunsBitIdentically) {
  // The placement derived on the object, made explicit, is the same interaction.
  Scene s = loadScene(resolveScenePath("sit_chair"));
  s.capture.duration_seconds = 1.0;
  s.drivers[0].particle_count = 400;
  Scene frozen = s;
  freezeObjectPlacements(frozen, s.object.load());
  ASSERT_FALSE(frozen.drivers[0].skinned.from_object);
  const std::optional<Vec3d> seat = placementPoint(frozen.drivers[0]);
  ASSERT_TRUE(seat.has_value());
  EXPECT_GT(seat->z(), 0.3);  // on the seat, not the floor
  EXPECT_FALSE(placementPoint(s.drivers[0]).has_value());
  EXPECT_EQ(landscape::signatureToJson(runScene(s, {}).signature),
            landscape::signatureToJson(runScene(frozen, {}).signature));
}

TEST(TransferPoints, ARigidlyMovedCopyGivesItsMove) {
  // B is A moved by t; every vertex of A corresponds to its own copy, with saliency rising
  // along x. The weighted points differ by t, and the shift is t (the top surfaces under the
  // two points differ by t.z too).
  analysis::SaliencyMap a, b;
  a.mesh = makeBox(Vec3f(0.6f, 0.4f, 0.5f), Vec3f(0, 0, 0.25f));
  b.mesh = a.mesh;
  const Vec3f t(0.3f, -0.2f, 0.1f);
  for (Vec3f& v : b.mesh.vertices) v += t;
  analysis::Correspondence c;
  for (std::size_t i = 0; i < a.mesh.vertexCount(); ++i) {
    a.saliency.push_back(0.5f + a.mesh.vertices[i].x());
    c.match_a.push_back(std::int32_t(i));
  }
  b.saliency = a.saliency;
  const TransferPoints p = transferPoints(a, b, c);
  EXPECT_TRUE(p.shift.isApprox(t.cast<double>(), 1e-6)) << p.shift.transpose();
  EXPECT_TRUE((p.b - p.a).isApprox(t.cast<double>(), 1e-6));
  EXPECT_GT(p.a.x(), 0.0);  // weighted towards the salient +x side
  // Only the most salient vertices (x = +0.3: saliency 0.8).
  EXPECT_NEAR(transferPoints(a, b, c, 0.75).a.x(), 0.3, 1e-6);
  c.match_a.pop_back();
  EXPECT_THROW(transferPoints(a, b, c), DataError);
  c.match_a.push_back(0);
  std::fill(a.saliency.begin(), a.saliency.end(), 0.f);
  EXPECT_THROW(transferPoints(a, b, c), DataError);
}

}  // namespace
}  // namespace il::scenes
