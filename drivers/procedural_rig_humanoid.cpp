// The procedural humanoid: capsule body, and the sit_down / lie_down / walk actions posed by
// root motion, spine lean, arm swing and two-bone leg IK towards planted ankle targets.
#include <cmath>
#include <limits>
#include <numbers>

#include "il/core/error.h"
#include "il/drivers/procedural_rig.h"
#include "il/drivers/procedural_rig_detail.h"

namespace il::drivers {
namespace {

using Quatd = Eigen::Quaterniond;
using Eigen::AngleAxisd;

enum HumanoidJoint : int {
  kPelvis,
  kSpine,
  kChest,
  kNeck,
  kHead,
  kShoulderL,
  kArmL,
  kForearmL,
  kHandL,
  kShoulderR,
  kArmR,
  kForearmR,
  kHandR,
  kThighL,
  kShinL,
  kFootL,
  kThighR,
  kShinR,
  kFootR,
  kJointCount
};

constexpr double kThigh = 0.42, kShin = 0.42;  // bone lengths (m)
constexpr double kAnkleHeight = 0.08;          // ankle above the floor with the foot flat
constexpr double kFootY = 0.09;                // lateral ankle offset from the body centre
constexpr double kStepSeconds = 0.55;          // one step at 1x
constexpr double kKeyStep = 1.0 / 30.0;        // key spacing of the 1x clip (s)
constexpr double kRestClearance = 0.005;       // body rests this far above a seat or bed
constexpr double kPi = std::numbers::pi;

/// Bind positions (model frame, m): 1.75 m tall, feet on z = 0, facing +x, left = +y.
const Vec3d kBind[kJointCount] = {{0, 0, 0.95},
                                  {0, 0, 1.07},
                                  {0, 0, 1.25},
                                  {0, 0, 1.46},
                                  {0, 0, 1.56},
                                  {0, 0.04, 1.42},
                                  {0, 0.19, 1.41},
                                  {0, 0.21, 1.12},
                                  {0, 0.22, 0.87},
                                  {0, -0.04, 1.42},
                                  {0, -0.19, 1.41},
                                  {0, -0.21, 1.12},
                                  {0, -0.22, 0.87},
                                  {0, kFootY, 0.92},
                                  {0, kFootY, 0.50},
                                  {0, kFootY, kAnkleHeight},
                                  {0, -kFootY, 0.92},
                                  {0, -kFootY, 0.50},
                                  {0, -kFootY, kAnkleHeight}};

SkinnedModel buildHumanoid() {
  SkinnedModel model;
  model.source = "procedural:humanoid";
  const std::vector<std::string> names = {
      "pelvis",    "spine",  "chest",      "neck",   "head",      "shoulder_l", "arm_l",
      "forearm_l", "hand_l", "shoulder_r", "arm_r",  "forearm_r", "hand_r",     "thigh_l",
      "shin_l",    "foot_l", "thigh_r",    "shin_r", "foot_r"};
  const std::vector<int> parents = {-1, 0, 1, 2, 3, 2, 5, 6, 7, 2, 9, 10, 11, 0, 13, 14, 0, 16, 17};
  model.skeleton = detail::skeletonFromPositions(
      names, parents, std::vector<Vec3d>(std::begin(kBind), std::end(kBind)));
  std::vector<detail::Capsule> c = {
      {kPelvis, {0, -0.07, 0.93}, {0, 0.07, 0.93}, 0.115, 0.115},
      {kSpine, {0, 0, 0.98}, {0, 0, 1.22}, 0.125, 0.135},
      {kChest, {0, 0, 1.24}, {0, 0, 1.36}, 0.145, 0.13},
      {kNeck, {0, 0, 1.42}, {0, 0, 1.55}, 0.05, 0.048},
      {kHead, {0.015, 0, 1.62}, {0.015, 0, 1.66}, 0.09, 0.09},
  };
  for (int side = 0; side < 2; ++side) {
    const double y = side == 0 ? 1.0 : -1.0;
    const int o = side == 0 ? 0 : kShoulderR - kShoulderL;
    const int l = side == 0 ? 0 : kThighR - kThighL;
    c.push_back({kShoulderL + o, {0, 0.03 * y, 1.41}, {0, 0.17 * y, 1.41}, 0.065, 0.06});
    c.push_back({kArmL + o, {0, 0.19 * y, 1.41}, {0, 0.21 * y, 1.12}, 0.05, 0.042});
    c.push_back({kForearmL + o, {0, 0.21 * y, 1.12}, {0, 0.22 * y, 0.87}, 0.042, 0.032});
    c.push_back({kHandL + o, {0.005, 0.22 * y, 0.855}, {0.01, 0.22 * y, 0.75}, 0.032, 0.028});
    c.push_back({kThighL + l, {0, kFootY * y, 0.92}, {0, kFootY * y, 0.50}, 0.08, 0.056});
    c.push_back({kShinL + l, {0, kFootY * y, 0.50}, {0, kFootY * y, 0.09}, 0.054, 0.04});
    c.push_back({kFootL + l, {-0.02, kFootY * y, 0.045}, {0.16, kFootY * y, 0.04}, 0.042, 0.035});
  }
  detail::buildCapsuleBody(model, c, {16, 4, 6}, 0.02);
  return model;
}

/// What an action asks of the body at one instant; solveBody() turns it into joint rotations.
struct BodyTargets {
  Vec3d pelvis{0, 0, 0.95};        ///< pelvis joint position
  Quatd root = Quatd::Identity();  ///< body orientation (rest: facing +x, z up)
  Vec3d ankle[2] = {{0, kFootY, kAnkleHeight}, {0, -kFootY, kAnkleHeight}};  ///< left, right
  double lean = 0.0;                 ///< forward bend of spine + chest (rad)
  double arm_swing[2] = {0.0, 0.0};  ///< shoulder pitch, + forward (rad)
  double elbow = 0.15;               ///< forearm flexion (rad)
  double head_pitch = 0.0;           ///< + looks down (rad)

  /// The same targets after a rigid motion of the world (x' = r x + t).
  BodyTargets moved(const Quatd& r, const Vec3d& t) const {
    BodyTargets b = *this;
    b.pelvis = r * pelvis + t;
    b.root = r * root;
    for (int i = 0; i < 2; ++i) b.ankle[i] = r * ankle[i] + t;
    return b;
  }
};

BodyTargets lerp(const BodyTargets& a, const BodyTargets& b, double s) {
  BodyTargets o = a;
  o.pelvis = a.pelvis + s * (b.pelvis - a.pelvis);
  o.root = a.root.slerp(s, b.root);
  for (int i = 0; i < 2; ++i) {
    o.ankle[i] = a.ankle[i] + s * (b.ankle[i] - a.ankle[i]);
    o.arm_swing[i] = a.arm_swing[i] + s * (b.arm_swing[i] - a.arm_swing[i]);
  }
  o.lean = a.lean + s * (b.lean - a.lean);
  o.elbow = a.elbow + s * (b.elbow - a.elbow);
  o.head_pitch = a.head_pitch + s * (b.head_pitch - a.head_pitch);
  return o;
}

Quatd yaw(double radians) {
  return Quatd(AngleAxisd(radians, Vec3d::UnitZ()));
}

/// Joint rotations for the targets. Legs: the knee lies in the plane of hip, ankle target and
/// the body's forward direction, bending forward; an unreachable target straightens the leg
/// towards it. Feet keep the root's orientation (flat on the floor when the root is upright).
detail::RigPose solveBody(const BodyTargets& b) {
  detail::RigPose p;
  p.root = b.pelvis;
  p.local.assign(kJointCount, Quatd::Identity());
  p.local[kPelvis] = b.root.normalized();
  const Vec3d Y = Vec3d::UnitY(), X = Vec3d::UnitX(), Z = Vec3d::UnitZ();
  p.local[kSpine] = Quatd(AngleAxisd(0.5 * b.lean, Y));
  p.local[kChest] = Quatd(AngleAxisd(0.5 * b.lean, Y));
  p.local[kHead] = Quatd(AngleAxisd(b.head_pitch, Y));
  for (int side = 0; side < 2; ++side) {
    const int o = side == 0 ? 0 : kShoulderR - kShoulderL;
    const double abduct = side == 0 ? 0.08 : -0.08;
    // A hanging arm (-z) swings forward (+x) under a negative rotation about y.
    p.local[kArmL + o] = Quatd(AngleAxisd(-b.arm_swing[side], Y)) * Quatd(AngleAxisd(abduct, X));
    p.local[kForearmL + o] = Quatd(AngleAxisd(-b.elbow, Y));
  }
  const Quatd root = p.local[kPelvis];
  const Vec3d forward = root * X;
  for (int side = 0; side < 2; ++side) {
    const int l = side == 0 ? 0 : kThighR - kThighL;
    const Vec3d hip = b.pelvis + root * (kBind[kThighL + l] - kBind[kPelvis]);
    const Vec3d toAnkle = b.ankle[side] - hip;
    const double d = std::clamp(toAnkle.norm(), 1e-6, kThigh + kShin);
    const Vec3d dir = toAnkle.normalized();
    Vec3d bend = forward - forward.dot(dir) * dir;
    bend = bend.norm() > 1e-9 ? bend.normalized() : dir.unitOrthogonal();
    const double cosA =
        std::clamp((kThigh * kThigh + d * d - kShin * kShin) / (2 * kThigh * d), -1.0, 1.0);
    const Vec3d knee = hip + kThigh * (cosA * dir + std::sqrt(1 - cosA * cosA) * bend);
    const Vec3d ankle = knee + kShin * (hip + d * dir - knee).normalized();
    const Quatd thigh = detail::frameRotation(-Z, X, knee - hip, forward);
    const Quatd shin = detail::frameRotation(-Z, X, ankle - knee, forward);
    p.local[kThighL + l] = root.conjugate() * thigh;
    p.local[kShinL + l] = thigh.conjugate() * shin;
    p.local[kFootL + l] = shin.conjugate() * root;
  }
  return p;
}

/// Steady gait along +x from the origin: the pelvis moves at step/kStepSeconds; feet are
/// planted at (k + 1/2) * step, alternating left (even k) and right, and swing on an arc.
BodyTargets gait(double t, double step) {
  BodyTargets b;
  const double u = t / kStepSeconds;
  const double k = std::floor(u);
  const double phi = u - k;
  b.pelvis = Vec3d(step * u, 0.0, 0.885 - 0.01 * std::cos(2 * kPi * phi));
  const int stance = static_cast<long long>(k) % 2 == 0 ? 0 : 1;
  const double side[2] = {kFootY, -kFootY};
  b.ankle[stance] = Vec3d((k + 0.5) * step, side[stance], kAnkleHeight);
  const double s = detail::smoothstep(phi);
  b.ankle[1 - stance] =
      Vec3d((k - 0.5 + 2 * s) * step, side[1 - stance], kAnkleHeight + 0.07 * std::sin(kPi * phi));
  for (int i = 0; i < 2; ++i) {
    b.arm_swing[1 - i] = 0.3 * (b.ankle[i].x() - b.pelvis.x()) / (0.5 * step);
  }
  b.lean = 0.06;
  return b;
}

/// Seated feet for a pelvis at b.pelvis (facing +x): the thigh horizontal and the shin
/// slanting forward to the floor when the seat is low; on a higher seat the thigh slopes down
/// (at most 10 degrees) so that a vertical shin still reaches the floor; higher still the feet
/// hang. The targets are reachable, so the leg IK reproduces exactly this knee.
void seatedAnkles(BodyTargets& b) {
  const double hipZ = b.pelvis.z() + kBind[kThighL].z() - kBind[kPelvis].z();
  const double drop = hipZ - kAnkleHeight;
  const double maxSlope = 10.0 * kPi / 180.0;
  double x, z;
  if (drop <= kShin) {
    x = kThigh + std::sqrt(kShin * kShin - drop * drop);
    z = kAnkleHeight;
  } else {
    const double slope = std::min(std::asin(std::min(1.0, (drop - kShin) / kThigh)), maxSlope);
    x = kThigh * std::cos(slope);
    z = hipZ - kThigh * std::sin(slope) - kShin;
  }
  b.ankle[0] = Vec3d(b.pelvis.x() + x, kFootY, z);
  b.ankle[1] = Vec3d(b.pelvis.x() + x, -kFootY, z);
}

constexpr double kSitStep = 0.55;
constexpr double kApproachEnd = 0.60;  // pelvis distance in front of the seat after the steps
constexpr double kSitPhases[4] = {2 * kStepSeconds, 1.1, 1.6, 0.6};  // steps, turn, lower, hold

double sitDuration() {
  return kSitPhases[0] + kSitPhases[1] + kSitPhases[2] + kSitPhases[3];
}

/// sit_down in the seat frame (seat centre at the origin on the floor, seated facing +x), with
/// the seated pelvis at height `seatPelvisZ`.
BodyTargets sitTargets(double t, double seatPelvisZ) {
  const double t1 = kSitPhases[0], t2 = t1 + kSitPhases[1], t3 = t2 + kSitPhases[2];
  // Two steps facing -x that end with the pelvis kApproachEnd in front of the seat.
  const Quatd back = yaw(kPi);
  const Vec3d walkOrigin(kApproachEnd + 2 * kSitStep, 0, 0);
  if (t <= t1) return gait(t, kSitStep).moved(back, walkOrigin);
  const BodyTargets walked = gait(t1, kSitStep).moved(back, walkOrigin);
  BodyTargets seated;
  seated.root = yaw(2 * kPi);
  seated.pelvis = Vec3d(0, 0, seatPelvisZ);
  seatedAnkles(seated);
  // After the turn the body stands upright over the feet where they stay while it sits down.
  BodyTargets standing = seated;
  standing.pelvis = Vec3d(seated.ankle[0].x(), 0, 0.90);
  for (int i = 0; i < 2; ++i) standing.ankle[i].z() = kAnkleHeight;
  seated.lean = 0.08;
  seated.arm_swing[0] = seated.arm_swing[1] = 0.1;
  seated.elbow = 0.55;
  if (t <= t2) {
    // Turn on the spot: the front (left) foot steps round first, then the right one.
    const double u = (t - t1) / kSitPhases[1];
    BodyTargets b = lerp(walked, standing, detail::smoothstep(u));
    b.root = yaw(kPi + kPi * detail::smoothstep(u));
    for (int i = 0; i < 2; ++i) {
      const double v = std::clamp(2 * u - i, 0.0, 1.0);
      b.ankle[i] = walked.ankle[i] + detail::smoothstep(v) * (standing.ankle[i] - walked.ankle[i]);
      b.ankle[i].z() += 0.05 * std::sin(kPi * v);
    }
    return b;
  }
  if (t >= t3) return seated;
  // Lower: lean forward over the feet while the pelvis goes back and down onto the seat.
  const double s = detail::ramp(t, t2, t3);
  BodyTargets b = lerp(standing, seated, s);
  b.lean += 0.5 * std::sin(kPi * s);
  b.arm_swing[0] = b.arm_swing[1] = b.arm_swing[0] + 0.5 * std::sin(kPi * s);
  b.head_pitch = -0.5 * b.lean;
  return b;
}

/// Lowest skinned vertex among those bound mostly (weight > 0.5) to `joint`: the buttocks
/// for the pelvis, which rest on the seat whatever the legs do.
double lowestBoundTo(const SkinnedModel& model, const std::vector<Vec3f>& v, int joint) {
  double lowest = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < v.size(); ++i) {
    for (auto k = model.skin.offsets[i]; k < model.skin.offsets[i + 1]; ++k) {
      if (model.skin.joints[k] == static_cast<std::uint32_t>(joint) &&
          model.skin.weights[k] > 0.5f) {
        lowest = std::min(lowest, static_cast<double>(v[i].z()));
      }
    }
  }
  return lowest;
}

/// Seated pelvis height at which the buttocks rest kRestClearance above a seat of height h
/// (fixed-point steps; the hip blend weights make the relation slightly non-linear).
double solveSeatPelvis(const SkinnedModel& model, double h) {
  double z = h + 0.13;
  for (int it = 0; it < 3; ++it) {
    const auto v = detail::skinPose(model, solveBody(sitTargets(sitDuration(), z)));
    z += h + kRestClearance - lowestBoundTo(model, v, kPelvis);
  }
  return z;
}

/// Supine orientation: body forward (+x) up (+z), body up (+z) along +x, left (+y) to -y.
Quatd supine() {
  Eigen::Matrix3d m;
  m << Vec3d::UnitZ(), -Vec3d::UnitY(), Vec3d::UnitX();
  return Quatd(m);
}

/// The lying end pose in the surface frame (centre at the origin, axis +x), pelvis at z.
BodyTargets lyingTargets(double pelvisX, double z, double h) {
  BodyTargets b;
  b.root = supine();
  b.pelvis = Vec3d(pelvisX, 0, z);
  for (int i = 0; i < 2; ++i) {
    const double y = i == 0 ? -kFootY : kFootY;  // left is -y when lying head to +x
    // The heel reaches 0.062 m below the ankle when the foot points up.
    b.ankle[i] = Vec3d(pelvisX - 0.86, y, h + 0.07);
  }
  b.elbow = 0.1;
  return b;
}

constexpr double kEdgeInset = 0.2;  // seat point behind the surface edge (m)
constexpr double kLiePhases[2] = {2.0, 0.8};

void requireSpeed(double f, const std::string& path) {
  detail::requireRange(f, 0.1, 16.0, path, "speed_factor");
}

}  // namespace

void SitDownAction::validate(const std::string& path) const {
  detail::requireFinite(seat_xy[0], path, "seat_xy");
  detail::requireFinite(seat_xy[1], path, "seat_xy");
  detail::requireRange(seat_height_metres, 0.2, 1.0, path, "seat_height_metres");
  detail::requireFinite(facing_deg, path, "facing_deg");
  requireSpeed(speed_factor, path);
}

void LieDownAction::validate(const std::string& path) const {
  detail::requireFinite(surface_xy[0], path, "surface_xy");
  detail::requireFinite(surface_xy[1], path, "surface_xy");
  detail::requireRange(surface_height_metres, 0.2, 1.0, path, "surface_height_metres");
  detail::requireRange(surface_length_metres, 1.0, 4.0, path, "surface_length_metres");
  detail::requireRange(surface_width_metres, 0.5, 4.0, path, "surface_width_metres");
  detail::requireFinite(axis_deg, path, "axis_deg");
  requireSpeed(speed_factor, path);
}

void WalkAction::validate(const std::string& path) const {
  detail::requireFinite(start_xy[0], path, "start_xy");
  detail::requireFinite(start_xy[1], path, "start_xy");
  detail::requireFinite(heading_deg, path, "heading_deg");
  detail::requireRange(distance_metres, 0.1, 50.0, path, "distance_metres");
  // Longer steps than 0.6 m put the planted ankle out of the legs' reach.
  detail::requireRange(step_metres, 0.2, 0.6, path, "step_metres");
  detail::requireFinite(ground_height_metres, path, "ground_height_metres");
  requireSpeed(speed_factor, path);
}

std::vector<std::string> proceduralRigNames() {
  return {"humanoid", "hand"};
}

std::vector<std::string> proceduralActionNames(const std::string& rig) {
  if (rig == "humanoid") return {"sit_down", "lie_down", "walk"};
  if (rig == "hand") return {"side_grasp", "top_grasp"};
  return {};
}

SkinnedModel makeHumanoid() {
  return buildHumanoid();
}

SkinnedModel humanoidSitDown(const SitDownAction& action) {
  action.validate();
  SkinnedModel model = buildHumanoid();
  const double z = solveSeatPelvis(model, action.seat_height_metres);
  const Quatd r = yaw(action.facing_deg * kPi / 180.0);
  const Vec3d t(action.seat_xy[0], action.seat_xy[1], 0);
  model.clips.push_back(
      detail::sampleClip(model.skeleton, "sit_down", sitDuration(), kKeyStep, action.speed_factor,
                         [&](double time) { return solveBody(sitTargets(time, z).moved(r, t)); }));
  model.validate();
  return model;
}

SkinnedModel humanoidLieDown(const LieDownAction& action) {
  action.validate();
  SkinnedModel model = buildHumanoid();
  const double h = action.surface_height_metres;
  const double seatZ = solveSeatPelvis(model, h);
  // Centre the body along the surface: head top is 0.80 m above the pelvis, heels 0.95 below.
  const double pelvisX = 0.075;
  const double edgeY = -0.5 * action.surface_width_metres + kEdgeInset;
  const Quatd toEdge = yaw(-0.5 * kPi);  // seated on the edge facing -y
  const Vec3d edge(pelvisX, edgeY, 0);
  // The back rests on the surface (the legs are posed separately, a little above it).
  double lieZ = h + 0.15;
  for (int it = 0; it < 3; ++it) {
    const auto v = detail::skinPose(model, solveBody(lyingTargets(pelvisX, lieZ, h)));
    const double back = std::min({lowestBoundTo(model, v, kPelvis), lowestBoundTo(model, v, kSpine),
                                  lowestBoundTo(model, v, kChest)});
    lieZ += h + kRestClearance - back;
  }
  const BodyTargets sat = sitTargets(sitDuration(), seatZ).moved(toEdge, edge);
  const BodyTargets lying = lyingTargets(pelvisX, lieZ, h);
  const double tSit = sitDuration(), tLie = tSit + kLiePhases[0];
  const auto pose = [&](double time) {
    if (time <= tSit) return sitTargets(time, seatZ).moved(toEdge, edge);
    if (time >= tLie) return lying;
    const double s = detail::ramp(time, tSit, tLie);
    BodyTargets b = lerp(sat, lying, s);
    b.pelvis.z() += 0.05 * std::sin(kPi * s);  // a little lift so the hips clear the edge
    for (int i = 0; i < 2; ++i) {
      // Feet rise beside the edge first, then swing over onto the surface.
      const Vec3d raised(sat.ankle[i].x(), sat.ankle[i].y(), h + 0.2);
      const double u = std::clamp((time - tSit) / kLiePhases[0], 0.0, 1.0);
      b.ankle[i] = u < 0.4
                       ? sat.ankle[i] + detail::smoothstep(u / 0.4) * (raised - sat.ankle[i])
                       : raised + detail::smoothstep((u - 0.4) / 0.6) * (lying.ankle[i] - raised);
    }
    return b;
  };
  const Quatd r = yaw(action.axis_deg * kPi / 180.0);
  const Vec3d t(action.surface_xy[0], action.surface_xy[1], 0);
  model.clips.push_back(detail::sampleClip(
      model.skeleton, "lie_down", tLie + kLiePhases[1], kKeyStep, action.speed_factor,
      [&](double time) { return solveBody(pose(time).moved(r, t)); }));
  model.validate();
  return model;
}

SkinnedModel humanoidWalk(const WalkAction& action) {
  action.validate();
  SkinnedModel model = buildHumanoid();
  const double steps = std::max(1.0, std::round(action.distance_metres / action.step_metres));
  const Quatd r = yaw(action.heading_deg * kPi / 180.0);
  const Vec3d t(action.start_xy[0], action.start_xy[1], action.ground_height_metres);
  model.clips.push_back(detail::sampleClip(
      model.skeleton, "walk", steps * kStepSeconds, kKeyStep, action.speed_factor,
      [&](double time) { return solveBody(gait(time, action.step_metres).moved(r, t)); }));
  model.validate();
  return model;
}

double topHeightAt(const TriangleMesh& mesh, double x, double y) {
  double top = std::numeric_limits<double>::quiet_NaN();
  for (const auto& tri : mesh.triangles) {
    const Vec3d a = mesh.vertices[tri[0]].cast<double>(), b = mesh.vertices[tri[1]].cast<double>(),
                c = mesh.vertices[tri[2]].cast<double>();
    const double det = (b.x() - a.x()) * (c.y() - a.y()) - (c.x() - a.x()) * (b.y() - a.y());
    if (std::abs(det) < 1e-14) continue;  // vertical or degenerate: no single height
    const double u = ((x - a.x()) * (c.y() - a.y()) - (c.x() - a.x()) * (y - a.y())) / det;
    const double v = ((b.x() - a.x()) * (y - a.y()) - (x - a.x()) * (b.y() - a.y())) / det;
    if (u < -1e-9 || v < -1e-9 || u + v > 1 + 1e-9) continue;
    const double z = a.z() + u * (b.z() - a.z()) + v * (c.z() - a.z());
    if (!(z <= top)) top = std::isnan(top) ? z : std::max(top, z);
  }
  return top;
}

namespace {

/// Area centroid (x, y) of the triangles whose centroid lies more than 0.1 m above `h`;
/// false when there are none (no backrest or headboard).
bool backCentroid(const TriangleMesh& mesh, double h, Vec3d& out) {
  Vec3d sum = Vec3d::Zero();
  double area = 0;
  for (std::size_t t = 0; t < mesh.triangleCount(); ++t) {
    const auto& tri = mesh.triangles[t];
    const Vec3d c =
        (mesh.vertices[tri[0]] + mesh.vertices[tri[1]] + mesh.vertices[tri[2]]).cast<double>() /
        3.0;
    if (c.z() <= h + 0.1) continue;
    const double a = mesh.triangleArea(t);
    sum += a * c;
    area += a;
  }
  if (area <= 0) return false;
  out = sum / area;
  return true;
}

double topAtCentre(const TriangleMesh& object, const std::string& source, Vec3d& centre) {
  const Aabb box = object.bounds();
  centre = box.center().cast<double>();
  const double h = topHeightAt(object, centre.x(), centre.y());
  if (std::isnan(h)) {
    throw DataError(source +
                    ": no surface straight below the centre of the object's bounds "
                    "to sit or lie on");
  }
  return h;
}

}  // namespace

SitDownAction sitDownFromObject(const TriangleMesh& object, SitDownAction base,
                                bool facingFromObject, const std::string& source) {
  Vec3d c;
  const double h = topAtCentre(object, source, c);
  Vec3d back;
  if (facingFromObject && backCentroid(object, h, back)) {
    const Vec3d away(c.x() - back.x(), c.y() - back.y(), 0);
    if (away.norm() > 0.02) base.facing_deg = std::atan2(away.y(), away.x()) * 180.0 / kPi;
  }
  // Walk to the front edge so that on a deep surface the feet still reach the floor.
  const double f = base.facing_deg * kPi / 180.0;
  const Vec3d dir(std::cos(f), std::sin(f), 0);
  double edge = 0;
  while (edge < 5.0) {
    const Vec3d p = c + (edge + 0.01) * dir;
    const double z = topHeightAt(object, p.x(), p.y());
    if (std::isnan(z) || z < h - 0.05) break;
    edge += 0.01;
  }
  const double forward = std::max(0.0, edge - kEdgeInset);
  base.seat_xy = {c.x() + forward * dir.x(), c.y() + forward * dir.y()};
  base.seat_height_metres = h;
  return base;
}

LieDownAction lieDownFromObject(const TriangleMesh& object, LieDownAction base,
                                const std::string& source) {
  Vec3d c;
  const double h = topAtCentre(object, source, c);
  const Vec3f size = object.bounds().sizes();
  const bool alongX = size.x() >= size.y();
  base.surface_xy = {c.x(), c.y()};
  base.surface_height_metres = h;
  base.surface_length_metres = alongX ? size.x() : size.y();
  base.surface_width_metres = alongX ? size.y() : size.x();
  base.axis_deg = alongX ? 0.0 : 90.0;
  Vec3d board;
  if (backCentroid(object, h, board)) {
    const double along = alongX ? board.x() - c.x() : board.y() - c.y();
    if (along < -0.02) base.axis_deg += 180.0;
  }
  return base;
}

WalkAction walkFromObject(const TriangleMesh& object, WalkAction base) {
  const Aabb box = object.bounds();
  const Vec3d c = box.center().cast<double>();
  const Vec3d half = 0.5 * box.sizes().cast<double>();
  const double f = base.heading_deg * kPi / 180.0;
  const Vec3d dir(std::cos(f), std::sin(f), 0);
  const double reach = half.x() * std::abs(dir.x()) + half.y() * std::abs(dir.y());
  const double inset = std::min(0.3, 0.25 * reach);
  base.start_xy = {c.x() - (reach - inset) * dir.x(), c.y() - (reach - inset) * dir.y()};
  base.distance_metres = std::max(0.1, 2 * (reach - inset));
  const double top = topHeightAt(object, c.x(), c.y());
  base.ground_height_metres = std::isnan(top) ? box.max().z() : top;
  return base;
}

}  // namespace il::drivers
