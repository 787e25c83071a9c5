#include "il/scenes/object_placement.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <limits>
#include <numbers>

#include "il/core/error.h"
#include "il/core/mesh_probes.h"

namespace il::scenes {
namespace {

constexpr double kDegree = std::numbers::pi / 180.0;

Eigen::Matrix3d axisRotation(const Vec3d& axis, double degrees) {
  return Eigen::AngleAxisd(degrees * kDegree, axis).toRotationMatrix();
}

Eigen::Matrix3d arrangementRotation(const Arrangement& a) {
  return axisRotation(Vec3d::UnitY(), a.tilt_y_deg) * axisRotation(Vec3d::UnitX(), a.tilt_x_deg) *
         axisRotation(Vec3d::UnitZ(), a.rotate_deg);
}

Vec3d toVec(const std::array<double, 3>& a) {
  return Vec3d(a[0], a[1], a[2]);
}
std::array<double, 3> toArray(const Vec3d& v) {
  return {v.x(), v.y(), v.z()};
}

/// The turn about the vertical axis through `pivot`, then a move by `shift`.
struct Orbit {
  Eigen::Matrix3d r;
  Vec3d pivot;
  Vec3d shift = Vec3d::Zero();

  Vec3d point(const Vec3d& p) const { return r * (p - pivot) + pivot + shift; }
  Vec3d direction(const Vec3d& d) const { return r * d; }
  /// Axis-aligned bounds of the turned box (contains it; exact at quarter turns).
  sph::RegionBox containing(const sph::RegionBox& b) const {
    Eigen::AlignedBox3d out;
    for (int k = 0; k < 8; ++k) {
      const Vec3d c((k & 1) ? b.max.x() : b.min.x(), (k & 2) ? b.max.y() : b.min.y(),
                    (k & 4) ? b.max.z() : b.min.z());
      out.extend(point(c));
    }
    return {out.min(), out.max()};
  }
  /// The box with its centre turned and the extents of the nearest quarter turn, so that a
  /// source keeps its volume (an enclosing box would emit more fluid than the template).
  void sameVolume(Vec3d& min, Vec3d& max, int degrees) const {
    const Vec3d centre = point(0.5 * (min + max));
    Vec3d half = 0.5 * (max - min);
    const int quarter = ((degrees + 45) / 90) % 4;
    if (quarter % 2 == 1) std::swap(half.x(), half.y());
    min = centre - half;
    max = centre + half;
  }
  void keyframe(KeyframeSpec& k) const {
    k.translate = toArray(point(toVec(k.translate)));
    if (r.isIdentity()) return;  // a move alone: the rotation stays exactly as written
    const Eigen::Matrix3d rot =
        r * rotationFromDegrees(k.rotate_deg).cast<double>().toRotationMatrix();
    k.rotate_deg = degreesFromRotation(rot);
  }
  void transform(TransformSpec& t) const {
    t.translate = toArray(point(toVec(t.translate)));
    if (r.isIdentity()) return;
    t.rotate_deg = degreesFromRotation(
        r * rotationFromDegrees(t.rotate_deg).cast<double>().toRotationMatrix());
  }
};

void orbitSph(DriverSpec& d, const Orbit& o, int degrees, const std::string& where) {
  drivers::SphDriverSettings& s = d.sph;
  if (s.wind_tunnel) {
    throw ConfigError(where + ": orbit_" + std::to_string(degrees) +
                      " cannot turn a wind tunnel (its inlet is fixed along +x); turn the object "
                      "with rot_ variants instead");
  }
  for (auto& block : s.fluid_blocks) {
    o.sameVolume(block.min, block.max, degrees);
    block.velocity = o.direction(block.velocity);
  }
  for (auto& emitter : s.emitters) {
    if (auto* box = std::get_if<sph::BoxEmitterSettings>(&emitter)) {
      o.sameVolume(box->min, box->max, degrees);
      box->velocity = o.direction(box->velocity);
    } else if (auto* nozzle = std::get_if<sph::NozzleEmitterSettings>(&emitter)) {
      nozzle->centre = o.point(nozzle->centre);
      nozzle->direction = o.direction(nozzle->direction);
    }
  }
  for (auto& sink : s.sinks) sink = o.containing(sink);
  if (s.kill_box) s.kill_box = o.containing(*s.kill_box);
  for (auto& b : d.boundaries) {
    if (b.box) {
      b.box = o.containing(*b.box);
    } else {
      o.transform(b.shape.transform);
    }
  }
  s.solver.gravity = o.direction(s.solver.gravity);
  if (d.stirrer) {
    for (auto& k : d.keyframes) o.keyframe(k);
    s.stirrer_keyframes = rigidKeyframes(d.keyframes);
  }
}

int parseDegrees(std::string_view text, std::string_view name, const std::string& where) {
  int value = -1;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (ec != std::errc() || end != text.data() + text.size() || text.empty() || value < 0 ||
      value >= 360) {
    throw ConfigError(where + ": variant '" + std::string(name) +
                      "' needs whole degrees in [0, 360)"
                      " after the prefix (e.g. rot_090, tilt_x_030, orbit_045)");
  }
  return value;
}

std::string threeDigits(int degrees) {
  std::string s = std::to_string(degrees);
  if (s.size() < 3) s.insert(0, 3 - s.size(), '0');
  return s;
}

}  // namespace

Eigen::Matrix3d upRotation(UpAxis up) {
  switch (up) {
    case UpAxis::Y:
      return axisRotation(Vec3d::UnitX(), 90.0);
    case UpAxis::X:
      return axisRotation(Vec3d::UnitY(), -90.0);
    case UpAxis::Z:
      break;
  }
  return Eigen::Matrix3d::Identity();
}

std::string_view upAxisName(UpAxis a) {
  switch (a) {
    case UpAxis::X:
      return "x";
    case UpAxis::Y:
      return "y";
    case UpAxis::Z:
      break;
  }
  return "z";
}

UpAxis upAxisFromName(std::string_view name, const std::string& where) {
  if (name == "x") return UpAxis::X;
  if (name == "y") return UpAxis::Y;
  if (name == "z") return UpAxis::Z;
  throw ConfigError(where + " is '" + std::string(name) + "' (valid: x, y, z)");
}

std::string_view fitRuleName(FitRule f) {
  switch (f) {
    case FitRule::Height:
      return "height";
    case FitRule::None:
      return "none";
    case FitRule::LargestExtent:
      break;
  }
  return "largest_extent";
}

FitRule fitRuleFromName(std::string_view name, const std::string& where) {
  if (name == "largest_extent") return FitRule::LargestExtent;
  if (name == "height") return FitRule::Height;
  if (name == "none") return FitRule::None;
  throw ConfigError(where + " is '" + std::string(name) +
                    "' (valid: largest_extent, height, none)");
}

std::string_view anchorName(Anchor a) {
  return a == Anchor::Opening ? "opening" : "bounds";
}

Anchor anchorFromName(std::string_view name, const std::string& where) {
  if (name == "bounds") return Anchor::Bounds;
  if (name == "opening") return Anchor::Opening;
  throw ConfigError(where + " is '" + std::string(name) + "' (valid: bounds, opening)");
}

Eigen::Vector2d anchorPoint(const TriangleMesh& mesh, Anchor anchor) {
  if (anchor == Anchor::Opening) {
    if (const std::optional<Opening> o = findOpening(mesh)) return {o->x, o->y};
  }
  return mesh.bounds().cast<double>().center().head<2>();
}

void PlacementSettings::validate(const std::string& path) const {
  // The same list as MeshSpec's units (scene.cpp keeps its converter private).
  static const std::array<std::string_view, 5> kUnits{"m", "cm", "mm", "in", "ft"};
  if (std::find(kUnits.begin(), kUnits.end(), units) == kUnits.end()) {
    throw ConfigError(path + "/units is '" + units + "' (valid: m, cm, mm, in, ft)");
  }
}

std::string Arrangement::name() const {
  if (!label.empty()) return label;
  std::string out;
  const auto add = [&](const char* prefix, int deg) {
    if (deg == 0) return;
    // Appended piecewise: GCC 12 warns falsely (-Wrestrict) on `"literal" + std::string`.
    if (!out.empty()) out += '+';
    out += prefix;
    out += threeDigits(deg);
  };
  add("rot_", rotate_deg);
  add("tilt_x_", tilt_x_deg);
  add("tilt_y_", tilt_y_deg);
  add("orbit_", orbit_deg);
  return out;
}

Arrangement Arrangement::parse(std::string_view name, const std::string& where) {
  Arrangement a;
  a.label = std::string(name);
  std::string_view rest = name;
  while (!rest.empty()) {
    const auto plus = rest.find('+');
    const std::string_view part = rest.substr(0, plus);
    rest = plus == std::string_view::npos ? std::string_view{} : rest.substr(plus + 1);
    const auto take = [&](std::string_view prefix, int& angle) {
      if (!part.starts_with(prefix)) return false;
      angle = parseDegrees(part.substr(prefix.size()), name, where);
      return true;
    };
    if (!take("rot_", a.rotate_deg) && !take("tilt_x_", a.tilt_x_deg) &&
        !take("tilt_y_", a.tilt_y_deg) && !take("orbit_", a.orbit_deg)) {
      throw ConfigError(where + ": variant '" + std::string(name) +
                        "' is not rot_DDD, tilt_x_DDD, tilt_y_DDD or orbit_DDD (joined by '+')");
    }
    if (plus != std::string_view::npos && rest.empty()) {
      throw ConfigError(where + ": variant '" + std::string(name) + "' ends in '+'");
    }
  }
  return a;
}

Arrangement Arrangement::fromKey(std::string_view key, int degrees, const std::string& where) {
  if (degrees < 0 || degrees >= 360) {
    throw ConfigError(where + " holds " + std::to_string(degrees) + " (whole degrees in [0, 360))");
  }
  Arrangement a;
  if (key == "rotate_deg") {
    a.rotate_deg = degrees;
    a.label = "rot_" + threeDigits(degrees);
  } else if (key == "tilt_x_deg") {
    a.tilt_x_deg = degrees;
    a.label = "tilt_x_" + threeDigits(degrees);
  } else if (key == "tilt_y_deg") {
    a.tilt_y_deg = degrees;
    a.label = "tilt_y_" + threeDigits(degrees);
  } else if (key == "orbit_deg") {
    a.orbit_deg = degrees;
    a.label = "orbit_" + threeDigits(degrees);
  } else {
    throw ConfigError(where + ": unknown variant key '" + std::string(key) +
                      "' (valid: rotate_deg, tilt_x_deg, tilt_y_deg, orbit_deg)");
  }
  return a;
}

std::array<double, 3> degreesFromRotation(const Eigen::Matrix3d& rotation) {
  // rotationFromDegrees builds Rz(c) Ry(b) Rx(a); eulerAngles(2, 1, 0) returns (c, b, a).
  const Vec3d zyx = rotation.eulerAngles(2, 1, 0);
  // + 0.0 turns -0 into 0 so that files do not show "-0.0".
  return {zyx[2] / kDegree + 0.0, zyx[1] / kDegree + 0.0, zyx[0] / kDegree + 0.0};
}

TransformSpec placementTransform(const TriangleMesh& fileMesh, const Aabb& templateBounds,
                                 const PlacementSettings& settings, const Arrangement& arrangement,
                                 std::optional<Eigen::Vector2d> templateAnchor) {
  if (fileMesh.vertices.empty()) throw DataError("placement: the object has no vertices");
  if (templateBounds.isEmpty()) throw DataError("placement: the template object is empty");
  const Eigen::Matrix3d up = upRotation(settings.up);
  // Bounds in double of the up-turned file mesh: the canonical frame before scaling.
  Eigen::AlignedBox3d box;
  for (const Vec3f& v : fileMesh.vertices) box.extend(up * v.cast<double>());
  const Eigen::AlignedBox3d target = templateBounds.cast<double>();
  double scale = 1.0;
  if (settings.fit == FitRule::LargestExtent) {
    const double extent = box.sizes().maxCoeff();
    if (!(extent > 0.0)) throw DataError("placement: the object's bounding box has zero size");
    scale = target.sizes().maxCoeff() / extent;
  } else if (settings.fit == FitRule::Height) {
    const double height = box.sizes().z();
    if (!(height > 0.0)) throw DataError("placement: the object's bounding box has zero height");
    scale = target.sizes().z() / height;
  }
  // Canonical: scaled, its anchor on the template's anchor in x/y, min z on the floor.
  Eigen::Vector2d objectAnchor = box.center().head<2>();
  if (settings.anchor != Anchor::Bounds) {
    TriangleMesh turned = fileMesh;
    for (Vec3f& v : turned.vertices) v = (up * v.cast<double>()).cast<float>();
    objectAnchor = anchorPoint(turned, settings.anchor);
  }
  const Eigen::Vector2d to = templateAnchor.value_or(target.center().head<2>());
  const Vec3d floorCentre(to.x(), to.y(), target.min().z());
  const Vec3d t0 = floorCentre - scale * Vec3d(objectAnchor.x(), objectAnchor.y(), box.min().z());
  // Variant: turn about the anchor at half the placed height, so that the turn about the
  // vertical axis keeps the anchor and a tilt leans the object in place; a tilt lifts or
  // sinks it, so stand it on the floor again.
  const Vec3d pivot = floorCentre + Vec3d(0, 0, 0.5 * scale * box.sizes().z());
  const Eigen::Matrix3d variant = arrangementRotation(arrangement);
  const Eigen::Matrix3d rotation = variant * up;
  Vec3d translate = variant * (t0 - pivot) + pivot;
  double minZ = std::numeric_limits<double>::infinity();
  for (const Vec3f& v : fileMesh.vertices) {
    minZ = std::min(minZ, (scale * (rotation * v.cast<double>()) + translate).z());
  }
  translate.z() += target.min().z() - minZ;

  TransformSpec t;
  t.translate = toArray(translate);
  t.rotate_deg = degreesFromRotation(rotation);
  t.scale = scale;
  return t;
}

void orbitDrivers(std::vector<DriverSpec>& drivers, int degrees, double axis_x, double axis_y,
                  const std::string& where) {
  if (degrees % 360 == 0) return;
  const Orbit o{axisRotation(Vec3d::UnitZ(), degrees), Vec3d(axis_x, axis_y, 0.0)};
  for (std::size_t i = 0; i < drivers.size(); ++i) {
    DriverSpec& d = drivers[i];
    const std::string path = where + "/drivers/" + std::to_string(i);
    if (d.type == "rigid") {
      for (auto& k : d.keyframes) o.keyframe(k);
    } else if (d.type == "sph") {
      orbitSph(d, o, degrees, path);
    } else if (d.type == "skinned") {
      // A rig action's placement is derived from the object or given in the action's own
      // terms (seat, path, target); only an animation file has a plain placement transform.
      const std::string& action = d.skinned.action;
      if (action == "side_grasp" || action == "top_grasp") {
        // A hand grasps from its approach azimuth around the target's vertical axis: the
        // orbit turns that azimuth (the paper's T3: the driver moved around the object),
        // and an explicit target turns about the orbit's axis too.
        drivers::GraspAction& g = d.skinned.grasp;
        g.approach_deg = std::fmod(g.approach_deg + degrees, 360.0);
        if (!d.skinned.from_object) {
          const Vec3d base = o.point(Vec3d(g.target_base[0], g.target_base[1], g.target_base[2]));
          g.target_base = {base.x(), base.y(), base.z()};
        }
        continue;
      }
      if (!d.skinned.rig.empty()) {
        throw ConfigError(path + ": orbit variants cannot move the skinned rig action '" +
                          d.skinned.action +
                          "' (its placement follows the object or the action's own keys); "
                          "turn the object with rot_ variants instead");
      }
      o.transform(d.skinned.transform);
    } else if (d.type == "replay") {
      throw ConfigError(path +
                        ": orbit variants cannot move a replay driver (its trajectories "
                        "are fixed in world space)");
    } else {
      throw ConfigError(path + ": orbit variants do not know how to move a '" + d.type +
                        "' driver");
    }
  }
}

void shiftDrivers(std::vector<DriverSpec>& drivers, const Vec3d& shift, const std::string& where) {
  const Orbit o{Eigen::Matrix3d::Identity(), Vec3d::Zero(), shift};
  const auto move2 = [&](std::array<double, 2>& xy) {
    xy[0] += shift.x();
    xy[1] += shift.y();
  };
  for (std::size_t i = 0; i < drivers.size(); ++i) {
    DriverSpec& d = drivers[i];
    const std::string path = where + "/drivers/" + std::to_string(i);
    if (d.type == "rigid") {
      for (auto& k : d.keyframes) o.keyframe(k);
    } else if (d.type == "sph") {
      if (d.sph.wind_tunnel) {
        throw ConfigError(path +
                          ": a wind tunnel cannot be moved (its inlet and walls are the "
                          "scene's frame); the object moves through it instead");
      }
      orbitSph(d, o, 0, path);
    } else if (d.type == "skinned") {
      SkinnedSpec& s = d.skinned;
      if (s.rig.empty()) {
        o.transform(s.transform);
        continue;
      }
      if (s.from_object) {
        throw ConfigError(path + ": the rig action '" + s.action +
                          "' is placed from the object; give its placement explicitly (as "
                          "freezeObjectPlacements does) to move it");
      }
      if (s.action == "sit_down") {
        move2(s.sit_down.seat_xy);
        s.sit_down.seat_height_metres += shift.z();
      } else if (s.action == "lie_down") {
        move2(s.lie_down.surface_xy);
        s.lie_down.surface_height_metres += shift.z();
      } else if (s.action == "walk") {
        move2(s.walk.start_xy);
        s.walk.ground_height_metres += shift.z();
      } else {
        for (int k = 0; k < 3; ++k) s.grasp.target_base[k] += shift[k];
      }
    } else if (d.type == "replay") {
      throw ConfigError(path +
                        ": a replay driver cannot be moved (its trajectories are fixed "
                        "in world space)");
    } else {
      throw ConfigError(path + ": do not know how to move a '" + d.type + "' driver");
    }
  }
}

}  // namespace il::scenes
