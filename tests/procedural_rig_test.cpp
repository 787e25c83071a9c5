// Procedural rigs: valid bind poses, and every action keeps the body out of the floor and the
// object while ending where it should (seat, bed, cup surface), at any speed factor.
#include "il/drivers/procedural_rig.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>

#include "il/core/closest_point.h"
#include "il/core/error.h"
#include "il/scenes/procedural.h"

namespace il::drivers {
namespace {

/// Bind-pose checks shared by both rigs: joints ordered, weights normalised and finite, at most
/// four influences, and the bind pose reproduces the bind mesh.
void expectValidBindPose(const SkinnedModel& m) {
  EXPECT_NO_THROW(m.validate());
  for (std::size_t j = 0; j < m.skeleton.size(); ++j) {
    EXPECT_LT(m.skeleton.joints[j].parent, static_cast<int>(j)) << m.skeleton.joints[j].name;
  }
  ASSERT_EQ(m.skin.vertexCount(), m.bind_mesh.vertexCount());
  for (std::size_t v = 0; v < m.skin.vertexCount(); ++v) {
    const auto b = m.skin.offsets[v], e = m.skin.offsets[v + 1];
    ASSERT_GE(e - b, 1u);
    ASSERT_LE(e - b, 4u);
    double sum = 0;
    for (auto k = b; k < e; ++k) {
      ASSERT_TRUE(std::isfinite(m.skin.weights[k]));
      ASSERT_GT(m.skin.weights[k], 0.f);
      sum += m.skin.weights[k];
    }
    ASSERT_NEAR(sum, 1.0, 1e-5) << "vertex " << v;
  }
  const TriangleMesh posed = poseMesh(m, kBindPose, 0.0);
  for (std::size_t v = 0; v < posed.vertexCount(); ++v) {
    ASSERT_LT((posed.vertices[v] - m.bind_mesh.vertices[v]).norm(), 1e-5f);
  }
}

TEST(ProceduralRig, HumanoidBindPoseIsValidAndHumanSized) {
  const SkinnedModel m = makeHumanoid();
  expectValidBindPose(m);
  EXPECT_EQ(m.skeleton.size(), 19u);
  const Aabb b = m.bind_mesh.bounds();
  EXPECT_NEAR(b.max().z(), 1.75, 0.01);
  EXPECT_NEAR(b.min().z(), 0.0, 0.01);
  EXPECT_GE(m.skeleton.find("forearm_l"), 0);
  EXPECT_GE(m.skeleton.find("foot_r"), 0);
}

TEST(ProceduralRig, HandBindPoseIsValidAndHandSized) {
  const SkinnedModel m = makeHand();
  expectValidBindPose(m);
  EXPECT_EQ(m.skeleton.size(), 16u);
  const Aabb b = m.bind_mesh.bounds();
  // Wrist joint to middle fingertip; across the spread thumb to the pinky side.
  EXPECT_NEAR(b.max().x(), 0.19, 0.01);
  EXPECT_GT(b.sizes().y(), 0.10);
  EXPECT_LT(b.sizes().y(), 0.16);
  EXPECT_LT(b.sizes().z(), 0.04);  // flat at rest
}

/// Skinned vertices of the model's clip at time t.
TriangleMesh at(const SkinnedModel& m, double t) {
  return poseMesh(m, 0, t);
}

/// Lowest vertex over the whole clip, sampled every 50 ms.
double lowestOverClip(const SkinnedModel& m) {
  double lowest = std::numeric_limits<double>::infinity();
  const double d = m.clips[0].duration_seconds;
  for (double t = 0; t <= d + 1e-9; t += 0.05)
    lowest = std::min<double>(lowest, at(m, t).bounds().min().z());
  return lowest;
}

Vec3f jointPosition(const SkinnedModel& m, const std::string& name, double t) {
  const auto local = sampleLocalPose(m.skeleton, m.clips[0], t);
  const auto global = globalPose(m.skeleton, local);
  return global[static_cast<std::size_t>(m.skeleton.find(name))].translation();
}

TEST(ProceduralRig, SitDownEndsOnTheSeatAndStaysAboveTheFloor) {
  for (double h : {0.40, 0.45, 0.6}) {
    SitDownAction a;
    a.seat_xy = {1.0, -0.5};
    a.seat_height_metres = h;
    a.facing_deg = 90;
    const SkinnedModel m = humanoidSitDown(a);
    EXPECT_NEAR(m.clips[0].duration_seconds, 4.4, 1e-9);
    EXPECT_GT(lowestOverClip(m), -0.01) << h;
    const double end = m.clips[0].duration_seconds;
    const TriangleMesh body = at(m, end);
    double seatLowest = 1e9;
    for (const Vec3f& p : body.vertices) {
      if (std::hypot(p.x() - 1.0, p.y() + 0.5) < 0.2)
        seatLowest = std::min<double>(seatLowest, p.z());
    }
    // Measured: 0 to +5 mm (the solve rests the buttocks 5 mm above the seat; on high seats
    // the thighs slope down and touch first).
    EXPECT_NEAR(seatLowest, h, 0.01) << h;
    const Vec3f pelvis = jointPosition(m, "pelvis", end);
    EXPECT_NEAR(pelvis.x(), 1.0, 0.03);
    EXPECT_NEAR(pelvis.y(), -0.5, 0.03);
    EXPECT_GT(pelvis.z(), h + 0.05);
    EXPECT_LT(pelvis.z(), h + 0.2);
    // Facing +y: the knees are in front of the pelvis.
    EXPECT_GT(jointPosition(m, "shin_l", end).y() - pelvis.y(), 0.3);
    // Standing at the start, 1.7 m in front of the seat.
    EXPECT_GT(jointPosition(m, "head", 0).z(), 1.45);
    EXPECT_GT(jointPosition(m, "pelvis", 0).y(), 0.9);
  }
}

TEST(ProceduralRig, LieDownEndsOnTheSurfaceAlongItsAxis) {
  LieDownAction a;
  a.surface_height_metres = 0.5;
  a.axis_deg = 90;  // head towards +y
  const SkinnedModel m = humanoidLieDown(a);
  EXPECT_GT(lowestOverClip(m), -0.01);
  const double end = m.clips[0].duration_seconds;
  const TriangleMesh body = at(m, end);
  double lowest = 1e9;
  for (const Vec3f& p : body.vertices) {
    // Surface is 1 m across x and 2 m along y.
    if (std::abs(p.x()) <= 0.5 && std::abs(p.y()) <= 1.0) lowest = std::min<double>(lowest, p.z());
  }
  EXPECT_NEAR(lowest, 0.5, 0.01);                   // measured +5 mm
  EXPECT_GT(body.bounds().min().z(), 0.5 - 0.003);  // the whole body is on the bed
  const Vec3f head = jointPosition(m, "head", end), pelvis = jointPosition(m, "pelvis", end);
  EXPECT_GT(head.y() - pelvis.y(), 0.5);
  EXPECT_LT(std::abs(head.x() - pelvis.x()), 0.1);
  EXPECT_LT(head.z(), 0.5 + 0.3);
  EXPECT_LT(body.bounds().max().z(), 0.5 + 0.45);
}

TEST(ProceduralRig, WalkKeepsAFootOnTheFloorAndCoversTheDistance) {
  WalkAction a;
  a.start_xy = {-1, 0};
  a.heading_deg = 0;
  a.distance_metres = 2.2;  // 4 steps of 0.55 m
  const SkinnedModel m = humanoidWalk(a);
  EXPECT_NEAR(m.clips[0].duration_seconds, 4 * 0.55, 1e-9);
  for (double t = 0; t <= m.clips[0].duration_seconds; t += 0.05) {
    const Aabb b = at(m, t).bounds();
    EXPECT_GT(b.min().z(), -0.01) << t;
    EXPECT_LT(b.min().z(), 0.02) << t;  // a foot is planted
    EXPECT_GT(b.max().z(), 1.6) << t;   // upright
  }
  const Vec3f end = jointPosition(m, "pelvis", m.clips[0].duration_seconds);
  EXPECT_NEAR(end.x(), 1.2, 0.01);
  EXPECT_NEAR(end.y(), 0.0, 0.01);
}

TEST(ProceduralRig, SpeedFactorDividesKeyTimes) {
  SitDownAction a;
  const SkinnedModel one = humanoidSitDown(a);
  a.speed_factor = 2;
  const SkinnedModel two = humanoidSitDown(a);
  a.speed_factor = 4;
  const SkinnedModel four = humanoidSitDown(a);
  EXPECT_NEAR(two.clips[0].duration_seconds, 0.5 * one.clips[0].duration_seconds, 1e-9);
  EXPECT_NEAR(four.clips[0].duration_seconds, 0.25 * one.clips[0].duration_seconds, 1e-9);
  for (double t : {0.3, 1.7, 2.9, 4.0}) {
    const TriangleMesh a1 = at(one, t), a2 = at(two, t / 2), a4 = at(four, t / 4);
    float worst = 0;
    for (std::size_t v = 0; v < a1.vertexCount(); ++v) {
      worst = std::max({worst, (a1.vertices[v] - a2.vertices[v]).norm(),
                        (a1.vertices[v] - a4.vertices[v]).norm()});
    }
    EXPECT_LT(worst, 1e-4f) << t;
  }
}

/// Per finger, the smallest distance from the vertices bound mostly to its distal joint to
/// the object (brute force, independent of the SurfaceQuery the grasp used).
std::vector<double> fingertipGaps(const SkinnedModel& hand, const TriangleMesh& body,
                                  const TriangleMesh& object) {
  std::vector<double> gaps;
  for (const char* f : {"thumb_3", "index_3", "middle_3", "ring_3", "pinky_3"}) {
    const auto j = static_cast<std::uint32_t>(hand.skeleton.find(f));
    double gap = 1e9;
    for (std::size_t v = 0; v < body.vertexCount(); ++v) {
      for (auto k = hand.skin.offsets[v]; k < hand.skin.offsets[v + 1]; ++k) {
        if (hand.skin.joints[k] == j && hand.skin.weights[k] > 0.5f) {
          gap = std::min<double>(gap, closestPointBruteForce(object, body.vertices[v]).distance);
        }
      }
    }
    gaps.push_back(gap);
  }
  return gaps;
}

TEST(ProceduralRig, SideGraspClosesFingersOntoTheSurfaceWithoutEnteringIt) {
  const float r = 0.05f, h = 0.2f;
  TriangleMesh bottle = scenes::makeCylinder(r, h, 64);
  bottle.transform(Affine3f(Eigen::Translation3f(0.3f, 0.1f, 0.f)));
  GraspAction a = graspFromObject(bottle, {});
  EXPECT_NEAR(a.target_radius_metres, r, 1e-3);
  EXPECT_NEAR(a.target_height_metres, h, 1e-6);
  a.approach_deg = 200;
  const SkinnedModel hand = handGrasp(GraspKind::Side, a, &bottle);
  const double end = hand.clips[0].duration_seconds;
  const TriangleMesh body = at(hand, end);
  const auto gaps = fingertipGaps(hand, body, bottle);
  int touching = 0;
  for (int f = 1; f < 5; ++f) {
    EXPECT_LT(gaps[f], 0.01) << "finger " << f;
    touching += gaps[f] < 0.004;
  }
  EXPECT_GE(touching, 3);
  // Outside the bottle all along the clip, approach and closing included.
  for (double t = 0; t <= end + 1e-9; t += 0.1) {
    for (const Vec3f& p : at(hand, t).vertices) {
      const double rho = std::hypot(p.x() - 0.3, p.y() - 0.1);
      if (p.z() > 0 && p.z() < h) {
        ASSERT_GT(rho, r - 0.003) << t << ": " << p.transpose();
      }
    }
  }
  for (const Vec3f& p : body.vertices) {
    const double rho = std::hypot(p.x() - 0.3, p.y() - 0.1);
    if (p.z() > 0 && p.z() < h) {
      ASSERT_GT(rho, r - 0.003) << p.transpose();
    }
  }
  // At the start the hand is approach_metres out.
  const TriangleMesh first = at(hand, 0);
  double nearest = 1e9;
  for (const Vec3f& p : first.vertices)
    nearest = std::min(nearest, std::hypot(p.x() - 0.3, p.y() - 0.1));
  EXPECT_GT(nearest, r + 0.1);
}

TEST(ProceduralRig, TopGraspHooksOverTheRimAndStaysOutOfTheOpening) {
  const float r = 0.06f, h = 0.12f;
  const TriangleMesh cup = scenes::makeCylinder(r, h, 64);
  GraspAction a = graspFromObject(cup, {});
  a.approach_deg = 0;
  const SkinnedModel hand = handGrasp(GraspKind::Top, a, &cup);
  const TriangleMesh body = at(hand, hand.clips[0].duration_seconds);
  const auto gaps = fingertipGaps(hand, body, cup);
  for (int f = 1; f < 5; ++f) EXPECT_LT(gaps[f], 0.01) << "finger " << f;
  for (const Vec3f& p : body.vertices) {
    const double rho = std::hypot(p.x(), p.y());
    if (p.z() < h - 0.003) {
      ASSERT_GT(rho, r - 0.003) << p.transpose();
    }
  }
  EXPECT_GT(at(hand, 0).bounds().min().z(), h + 0.1);
}

TEST(ProceduralRig, GraspWithoutMeshClosesOntoTheAnalyticCylinder) {
  GraspAction a;
  a.target_radius_metres = 0.04;
  a.target_height_metres = 0.15;
  const SkinnedModel hand = handGrasp(GraspKind::Side, a, nullptr);
  const TriangleMesh cylinder = scenes::makeCylinder(0.04f, 0.15f, 96);
  const auto gaps = fingertipGaps(hand, at(hand, hand.clips[0].duration_seconds), cylinder);
  for (int f = 1; f < 5; ++f) EXPECT_LT(gaps[f], 0.01) << "finger " << f;
}

TEST(ProceduralRig, ObjectPlacementFindsSeatHeightAndFacing) {
  // A seat box 0.5 x 0.5 with its top at 0.45 and a backrest on the -x side.
  TriangleMesh chair = scenes::makeBox(Vec3f(0.5f, 0.5f, 0.05f), Vec3f(0, 0, 0.425f));
  chair.append(scenes::makeBox(Vec3f(0.05f, 0.5f, 0.45f), Vec3f(-0.225f, 0, 0.675f)));
  chair.append(scenes::makeBox(Vec3f(0.05f, 0.05f, 0.4f), Vec3f(0.2f, 0.2f, 0.2f)));
  EXPECT_NEAR(topHeightAt(chair, 0.0, 0.0), 0.45, 1e-6);
  EXPECT_NEAR(topHeightAt(chair, 0.2, 0.2), 0.45, 1e-6);
  EXPECT_TRUE(std::isnan(topHeightAt(chair, 1.0, 0.0)));
  const SitDownAction s = sitDownFromObject(chair, {}, true, "chair");
  EXPECT_NEAR(s.seat_height_metres, 0.45, 1e-6);
  EXPECT_NEAR(s.facing_deg, 0.0, 1e-6);  // away from the back
  // A bed 2 x 1 x 0.5: sitting facing -y moves the seat 0.2 m behind the edge.
  const TriangleMesh bed = scenes::makeBox(Vec3f(2.f, 1.f, 0.5f), Vec3f(0, 0, 0.25f));
  SitDownAction edge;
  edge.facing_deg = -90;
  edge = sitDownFromObject(bed, edge, true, "bed");
  EXPECT_NEAR(edge.seat_xy[1], -0.3, 0.011);
  EXPECT_NEAR(edge.seat_height_metres, 0.5, 1e-6);
  const LieDownAction l = lieDownFromObject(bed, {}, "bed");
  EXPECT_NEAR(l.surface_length_metres, 2.0, 1e-6);
  EXPECT_NEAR(l.surface_width_metres, 1.0, 1e-6);
  EXPECT_NEAR(l.axis_deg, 0.0, 1e-9);
  const WalkAction w =
      walkFromObject(scenes::makeBox(Vec3f(3, 3, 0.05f), Vec3f(0, 0, -0.025f)), {});
  EXPECT_NEAR(w.start_xy[0], -1.2, 1e-6);
  EXPECT_NEAR(w.distance_metres, 2.4, 1e-6);
  // Two blocks with a gap in the middle: nothing to sit on at the centre.
  TriangleMesh gap = scenes::makeBox(Vec3f(0.2f, 1, 0.4f), Vec3f(-1, 0, 0.2f));
  gap.append(scenes::makeBox(Vec3f(0.2f, 1, 0.4f), Vec3f(1, 0, 0.2f)));
  EXPECT_THROW(sitDownFromObject(gap, {}, true, "gap"), DataError);
}

TEST(ProceduralRig, ActionsRejectBadParametersNamingThePath) {
  SitDownAction s;
  s.seat_height_metres = 5;
  try {
    s.validate("/drivers/0");
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("/drivers/0/seat_height_metres"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("5"), std::string::npos);
  }
  WalkAction w;
  w.speed_factor = 0;
  EXPECT_THROW(humanoidWalk(w), ConfigError);
  GraspAction g;
  g.target_radius_metres = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(handGrasp(GraspKind::Top, g), ConfigError);
  LieDownAction l;
  l.surface_length_metres = 0.5;
  EXPECT_THROW(humanoidLieDown(l), ConfigError);
  EXPECT_EQ(proceduralActionNames("hand").size(), 2u);
  EXPECT_TRUE(proceduralActionNames("robot").empty());
}

}  // namespace
}  // namespace il::drivers
