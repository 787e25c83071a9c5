// The procedural right hand and its grasps: place the palm against (side) or over (top) the
// object, then close each finger joint by joint until its links meet the object's surface,
// the way GraspIt!-style grasp planners close a hand (without force closure).
#include <cmath>
#include <functional>
#include <limits>
#include <memory>
#include <numbers>

#include "il/core/closest_point.h"
#include "il/core/error.h"
#include "il/drivers/procedural_rig.h"
#include "il/drivers/procedural_rig_detail.h"

namespace il::drivers {
namespace {

using Quatd = Eigen::Quaterniond;
using Eigen::AngleAxisd;

constexpr double kPi = std::numbers::pi;
constexpr int kFingers = 5;  // thumb, index, middle, ring, pinky
constexpr int kJointCount = 1 + 3 * kFingers;
constexpr double kPalmHalfThickness = 0.0115;   // palm surface at hand z = -this (m)
constexpr double kClearance = 0.004;            // palm to object at the grasp (m)
constexpr double kContactTolerance = 0.0015;    // a link touches within this (m)
constexpr double kCloseStep = 0.5 * kPi / 180;  // joint increment of the closing search
constexpr double kKeyStep = 1.0 / 30.0;
constexpr double kPhases[3] = {1.0, 0.8, 0.6};  // approach, close, hold (s at 1x)
const Vec3d kPalmCentre(0.05, 0.0, -kPalmHalfThickness);

/// One finger: base joint position, bone direction and flexion axis at rest (hand frame),
/// link lengths, radii at the joints and the tip, joint limits.
struct Finger {
  Vec3d base;
  Vec3d dir;
  Vec3d axis;
  double length[3];
  double radius[4];
  double limit[3];
};

std::array<Finger, kFingers> fingers() {
  std::array<Finger, kFingers> f{};
  // The thumb leaves the palm plane only slightly at rest, so that the palm can be laid
  // against an object; opposition comes from its flexion axis.
  const Vec3d thumbDir = Vec3d(0.55, 0.75, -0.1).normalized();
  // Positive rotation about the axis turns the thumb towards the front of the palm and across.
  const Vec3d thumbAxis = thumbDir.cross(Vec3d(0.35, -0.5, -1.0).normalized()).normalized();
  f[0] = {{0.022, 0.022, 0.0},
          thumbDir,
          thumbAxis,
          {0.042, 0.032, 0.027},
          {0.012, 0.0098, 0.0088, 0.0078},
          {1.0, 1.0, 1.2}};
  const double y[4] = {0.027, 0.009, -0.009, -0.027};
  const double x[4] = {0.088, 0.092, 0.088, 0.080};
  const double len[4][3] = {
      {0.045, 0.025, 0.02}, {0.048, 0.028, 0.02}, {0.046, 0.027, 0.019}, {0.037, 0.02, 0.018}};
  const double scale[4] = {1.0, 1.05, 0.97, 0.85};
  for (int i = 0; i < 4; ++i) {
    const double s = scale[i];
    // +y flexion curls a finger along +x towards the palm side (-z).
    f[1 + i] = {{x[i], y[i], 0.0},
                Vec3d::UnitX(),
                Vec3d::UnitY(),
                {len[i][0], len[i][1], len[i][2]},
                {0.0095 * s, 0.0085 * s, 0.0078 * s, 0.007 * s},
                {1.6, 1.75, 1.4}};
  }
  return f;
}

int jointOf(int finger, int link) {
  return 1 + 3 * finger + link;
}

SkinnedModel buildHand() {
  SkinnedModel model;
  model.source = "procedural:hand";
  const auto f = fingers();
  const char* fingerNames[kFingers] = {"thumb", "index", "middle", "ring", "pinky"};
  std::vector<std::string> names{"wrist"};
  std::vector<int> parents{-1};
  std::vector<Vec3d> positions{Vec3d::Zero()};
  for (int i = 0; i < kFingers; ++i) {
    Vec3d p = f[i].base;
    for (int k = 0; k < 3; ++k) {
      names.push_back(std::string(fingerNames[i]) + "_" + std::to_string(k + 1));
      parents.push_back(k == 0 ? 0 : jointOf(i, k - 1));
      positions.push_back(p);
      p += f[i].length[k] * f[i].dir;
    }
  }
  model.skeleton = detail::skeletonFromPositions(names, parents, positions);
  std::vector<detail::Capsule> c;
  c.push_back({0, {0.006, -0.022, 0}, {0.006, 0.022, 0}, 0.0115, 0.0115});
  for (int i = 1; i < kFingers; ++i) {
    c.push_back(
        {0, {0.008, 0.75 * f[i].base.y(), 0}, f[i].base - Vec3d(0.006, 0, 0), 0.0115, 0.0105});
  }
  for (int i = 0; i < kFingers; ++i) {
    Vec3d p = f[i].base;
    for (int k = 0; k < 3; ++k) {
      const Vec3d q = p + f[i].length[k] * f[i].dir;
      c.push_back({jointOf(i, k), p, q, f[i].radius[k], f[i].radius[k + 1]});
      p = q;
    }
  }
  detail::buildCapsuleBody(model, c, {12, 3, 4}, 0.004);
  return model;
}

/// Distance from a point to the object's surface: the mesh when given, else the closed
/// cylinder of the action.
using SurfaceDistance = std::function<double(const Vec3d&)>;

SurfaceDistance cylinderDistance(const GraspAction& a) {
  return [a](const Vec3d& p) {
    const double rho = std::hypot(p.x() - a.target_base[0], p.y() - a.target_base[1]);
    const double z0 = a.target_base[2], z1 = z0 + a.target_height_metres;
    const double r = a.target_radius_metres;
    if (p.z() >= z0 && p.z() <= z1 && rho <= r) return std::min({r - rho, p.z() - z0, z1 - p.z()});
    const double dr = std::max(rho - r, 0.0);
    const double dz = p.z() < z0 ? z0 - p.z() : std::max(p.z() - z1, 0.0);
    return std::hypot(dr, dz);
  };
}

/// The hand pose: wrist placement plus one flexion angle per finger joint.
struct HandState {
  Vec3d wrist = Vec3d::Zero();
  Quatd rotation = Quatd::Identity();  ///< world from hand
  double angle[kFingers][3] = {};
};

detail::RigPose handPose(const std::array<Finger, kFingers>& f, const HandState& s) {
  detail::RigPose p;
  p.root = s.wrist;
  p.local.assign(kJointCount, Quatd::Identity());
  p.local[0] = s.rotation;
  for (int i = 0; i < kFingers; ++i) {
    for (int k = 0; k < 3; ++k)
      p.local[jointOf(i, k)] = Quatd(AngleAxisd(s.angle[i][k], f[i].axis));
  }
  return p;
}

/// True when link `k` of finger `i` is within kContactTolerance of the surface (5 points
/// along the link axis, each compared with the link radius there).
bool linkTouches(const Skeleton& skel, const std::array<Finger, kFingers>& f, const HandState& s,
                 int i, int k, const SurfaceDistance& dist) {
  const detail::RigFrames fr = detail::forwardKinematics(skel, handPose(f, s));
  const auto j = static_cast<std::size_t>(jointOf(i, k));
  const Vec3d a = fr.position[j];
  const Vec3d b = a + fr.rotation[j] * (f[i].length[k] * f[i].dir);
  for (int n = 0; n <= 4; ++n) {
    const double t = n / 4.0;
    const double r = f[i].radius[k] + t * (f[i].radius[k + 1] - f[i].radius[k]);
    if (dist(a + t * (b - a)) <= r + kContactTolerance) return true;
  }
  return false;
}

/// Closes finger `i` from its current angles: all free joints flex together by kCloseStep;
/// when a link touches, it and every link closer to the palm stop, the outer ones go on,
/// until every link touches or has reached its limit.
void closeFinger(const Skeleton& skel, const std::array<Finger, kFingers>& f, HandState& s, int i,
                 const SurfaceDistance& dist) {
  bool frozen[3] = {false, false, false};
  for (int iteration = 0; iteration < 2000; ++iteration) {
    for (int k = 2; k >= 0; --k) {
      if (!frozen[k] && linkTouches(skel, f, s, i, k, dist)) {
        for (int m = 0; m <= k; ++m) frozen[m] = true;
      }
    }
    bool moved = false;
    for (int k = 0; k < 3; ++k) {
      if (frozen[k]) continue;
      if (s.angle[i][k] + kCloseStep > f[i].limit[k]) {
        frozen[k] = true;
        continue;
      }
      s.angle[i][k] += kCloseStep;
      moved = true;
    }
    if (!moved) return;
  }
}

/// @brief Slides the hand (pose `s`) along `dir` (unit) until its nearest vertex is
/// kClearance from the surface: sphere tracing on the unsigned distance, so the hand must
/// start outside with the object ahead. Travels at most `maxTravel`; returns false when the
/// object was not met (the hand is then left where it started).
bool slideUntilNear(const SkinnedModel& model, const std::array<Finger, kFingers>& f, HandState& s,
                    const Vec3d& dir, double maxTravel, const SurfaceDistance& dist) {
  const std::vector<Vec3f> v = detail::skinPose(model, handPose(f, s));
  double travelled = 0;
  for (int it = 0; it < 400; ++it) {
    double nearest = std::numeric_limits<double>::infinity();
    for (const Vec3f& p : v) nearest = std::min(nearest, dist(p.cast<double>() + travelled * dir));
    const double step = nearest - kClearance;
    if (step < 1e-5) {
      s.wrist += travelled * dir;
      return true;
    }
    travelled += step;
    if (travelled > maxTravel) return false;
  }
  s.wrist += travelled * dir;
  return true;
}

}  // namespace

void GraspAction::validate(const std::string& path) const {
  for (double v : target_base) detail::requireFinite(v, path, "target_base");
  detail::requireRange(target_radius_metres, 0.01, 0.5, path, "target_radius_metres");
  detail::requireRange(target_height_metres, 0.02, 2.0, path, "target_height_metres");
  detail::requireFinite(approach_deg, path, "approach_deg");
  detail::requireRange(grasp_height_fraction, 0.05, 0.95, path, "grasp_height_fraction");
  detail::requireRange(approach_metres, 0.0, 2.0, path, "approach_metres");
  detail::requireRange(speed_factor, 0.1, 16.0, path, "speed_factor");
}

SkinnedModel makeHand() {
  return buildHand();
}

SkinnedModel handGrasp(GraspKind kind, const GraspAction& action, const TriangleMesh* object) {
  action.validate();
  SkinnedModel model = buildHand();
  const auto f = fingers();
  std::shared_ptr<SurfaceQuery> query;
  SurfaceDistance dist = cylinderDistance(action);
  if (object) {
    query = std::make_shared<SurfaceQuery>(*object);
    dist = [query](const Vec3d& p) {
      return static_cast<double>(query->closest(p.cast<float>()).distance);
    };
  }
  const Vec3d base(action.target_base[0], action.target_base[1], action.target_base[2]);
  const double az = action.approach_deg * kPi / 180.0;
  const Vec3d dir(std::cos(az), std::sin(az), 0.0);
  const Vec3d Z = Vec3d::UnitZ();
  HandState open;
  for (int i = 0; i < kFingers; ++i) {
    for (int k = 0; k < 3; ++k) open.angle[i][k] = i == 0 ? 0.1 : 0.15;
  }
  Vec3d approach;
  Vec3d palm;  // where the palm centre would be if it touched the cylinder
  if (kind == GraspKind::Side) {
    // Palm towards the axis, fingers wrapping round horizontally, thumb up.
    Eigen::Matrix3d m;
    m << Z.cross(dir), Z, dir;
    open.rotation = Quatd(m);
    const double height = action.grasp_height_fraction * action.target_height_metres;
    palm = base + Z * height + dir * (action.target_radius_metres + kClearance);
    approach = dir;
  } else {
    // Palm down over the opening, fingers along approach_deg, hooking over the rim.
    Eigen::Matrix3d m;
    m << dir, Z.cross(dir), Z;
    open.rotation = Quatd(m);
    palm = base + Z * (action.target_height_metres + kClearance);
    approach = Z;
  }
  // Start a margin out and slide the open hand in until its nearest part is kClearance from
  // the real surface (a handle, a flared rim or the thumb may meet it before the palm does).
  const double margin = 0.1;
  open.wrist = palm - open.rotation * kPalmCentre + margin * approach;
  if (!slideUntilNear(model, f, open, -approach, 2 * margin, dist)) open.wrist -= margin * approach;
  HandState start = open;
  start.wrist += action.approach_metres * approach;
  HandState closed = open;
  for (int i = 0; i < kFingers; ++i) closeFinger(model.skeleton, f, closed, i, dist);

  const double t1 = kPhases[0], t2 = t1 + kPhases[1];
  const auto pose = [&](double t) {
    HandState s = open;
    if (t <= t1) {
      const double u = detail::ramp(t, 0, t1);
      s.wrist = start.wrist + u * (open.wrist - start.wrist);
    } else {
      const double u = detail::ramp(t, t1, t2);
      for (int i = 0; i < kFingers; ++i) {
        for (int k = 0; k < 3; ++k) {
          s.angle[i][k] = open.angle[i][k] + u * (closed.angle[i][k] - open.angle[i][k]);
        }
      }
    }
    return handPose(f, s);
  };
  model.clips.push_back(detail::sampleClip(model.skeleton,
                                           kind == GraspKind::Side ? "side_grasp" : "top_grasp",
                                           t2 + kPhases[2], kKeyStep, action.speed_factor, pose));
  model.validate();
  return model;
}

GraspAction graspFromObject(const TriangleMesh& object, GraspAction base) {
  const Aabb box = object.bounds();
  const Vec3f c = box.center();
  const Vec3f size = box.sizes();
  base.target_base = {c.x(), c.y(), box.min().z()};
  base.target_radius_metres = 0.5 * std::min(size.x(), size.y());
  base.target_height_metres = size.z();
  return base;
}

}  // namespace il::drivers
