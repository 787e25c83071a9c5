#pragma once
/// @file
/// @brief Internals shared by the procedural rigs (drivers/procedural_rig_*.cpp): capsule
/// bodies, distance-based skin weights, a tiny forward kinematics for authoring poses, and
/// sampling a pose function into an AnimationClip. Not part of the public API.

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <functional>
#include <numbers>
#include <sstream>
#include <string>
#include <vector>

#include "il/core/error.h"
#include "il/drivers/skinned_mesh.h"

namespace il::drivers::detail {

/// A tapered capsule bound to one joint: segment a-b (model frame at the bind pose), radius
/// ra at a and rb at b (m).
struct Capsule {
  int joint = 0;
  Vec3d a, b;
  double ra = 0.0, rb = 0.0;
};

/// Point-to-capsule-surface distance (0 inside), used for the skin weights.
inline double capsuleDistance(const Capsule& c, const Vec3d& p) {
  const Vec3d ab = c.b - c.a;
  const double len2 = ab.squaredNorm();
  const double s = len2 > 0 ? std::clamp((p - c.a).dot(ab) / len2, 0.0, 1.0) : 0.0;
  const double r = c.ra + s * (c.rb - c.ra);
  return std::max(0.0, (p - (c.a + s * ab)).norm() - r);
}

/// Appends a closed tessellated capsule (hemispherical caps of radius ra and rb joined by a
/// cone) with outward winding; returns the index of its first vertex.
inline std::uint32_t appendCapsule(TriangleMesh& mesh, const Capsule& c, int segments, int capRings,
                                   int bodyRings) {
  const double pi = std::numbers::pi;
  const Vec3d w = (c.b - c.a).normalized();
  const Vec3d helper = std::abs(w.z()) < 0.9 ? Vec3d::UnitZ() : Vec3d::UnitX();
  const Vec3d u = w.cross(helper).normalized();
  const Vec3d v = w.cross(u);
  const double len = (c.b - c.a).norm();
  // Profile (axial offset from a, ring radius), bottom pole excluded, top pole excluded.
  std::vector<std::array<double, 2>> profile;
  for (int i = 1; i <= capRings; ++i) {
    const double phi = -pi / 2 + (pi / 2) * i / capRings;
    profile.push_back({c.ra * std::sin(phi), c.ra * std::cos(phi)});
  }
  for (int i = 1; i < bodyRings; ++i) {
    const double f = static_cast<double>(i) / bodyRings;
    profile.push_back({len * f, c.ra + f * (c.rb - c.ra)});
  }
  for (int i = 0; i < capRings; ++i) {
    const double phi = (pi / 2) * i / capRings;
    profile.push_back({len + c.rb * std::sin(phi), c.rb * std::cos(phi)});
  }
  const auto first = static_cast<std::uint32_t>(mesh.vertices.size());
  mesh.vertices.push_back((c.a - c.ra * w).cast<float>());
  for (const auto& [s, r] : profile) {
    for (int k = 0; k < segments; ++k) {
      const double t = 2 * pi * k / segments;
      mesh.vertices.push_back(
          (c.a + s * w + r * (std::cos(t) * u + std::sin(t) * v)).cast<float>());
    }
  }
  mesh.vertices.push_back((c.b + c.rb * w).cast<float>());
  const auto rings = static_cast<std::uint32_t>(profile.size());
  const auto n = static_cast<std::uint32_t>(segments);
  const auto at = [&](std::uint32_t ring, std::uint32_t k) { return first + 1 + ring * n + k % n; };
  const std::uint32_t top = first + 1 + rings * n;
  // u, v, w is right-handed, so (k, k+1) runs counter-clockwise seen from +w.
  for (std::uint32_t k = 0; k < n; ++k) {
    mesh.triangles.push_back({first, at(0, k + 1), at(0, k)});
    for (std::uint32_t r = 0; r + 1 < rings; ++r) {
      mesh.triangles.push_back({at(r, k), at(r, k + 1), at(r + 1, k + 1)});
      mesh.triangles.push_back({at(r, k), at(r + 1, k + 1), at(r + 1, k)});
    }
    mesh.triangles.push_back({at(rings - 1, k), at(rings - 1, k + 1), top});
  }
  return first;
}

/// Tessellation of a capsule body.
struct Tessellation {
  int segments = 16, cap_rings = 4, body_rings = 6;
};

/// @brief Builds the bind mesh (one closed capsule per entry, merged: a closed-ish soup) and
/// smooth linear-blend weights.
///
/// Weight of joint j at a vertex = 1 / (d_j + falloff)^3, d_j the distance to the nearest
/// capsule surface of j, over the candidates {own joint, its parent, its children}: limiting
/// the candidates to the skeleton neighbourhood keeps a hanging hand from following the thigh
/// it happens to be near. Influences under 1 % are dropped, at most 4 kept, then normalised.
inline void buildCapsuleBody(SkinnedModel& model, const std::vector<Capsule>& capsules,
                             const Tessellation& tess, double falloff) {
  const Skeleton& skeleton = model.skeleton;
  const std::size_t nj = skeleton.size();
  std::vector<std::vector<int>> neighbours(nj);
  for (std::size_t j = 0; j < nj; ++j) {
    neighbours[j].push_back(static_cast<int>(j));
    const int p = skeleton.joints[j].parent;
    if (p >= 0) {
      neighbours[j].push_back(p);
      neighbours[static_cast<std::size_t>(p)].push_back(static_cast<int>(j));
    }
  }
  model.bind_mesh = TriangleMesh{};
  model.skin = SkinWeights{};
  for (const Capsule& c : capsules) {
    const std::uint32_t first =
        appendCapsule(model.bind_mesh, c, tess.segments, tess.cap_rings, tess.body_rings);
    for (std::size_t v = first; v < model.bind_mesh.vertices.size(); ++v) {
      const Vec3d p = model.bind_mesh.vertices[v].cast<double>();
      std::vector<std::pair<float, std::uint32_t>> w;
      for (int j : neighbours[static_cast<std::size_t>(c.joint)]) {
        double d = 1e9;
        for (const Capsule& o : capsules) {
          if (o.joint == j) d = std::min(d, capsuleDistance(o, p));
        }
        if (d < 1e8)
          w.push_back(
              {static_cast<float>(1.0 / std::pow(d + falloff, 3)), static_cast<std::uint32_t>(j)});
      }
      std::sort(w.begin(), w.end(), [](const auto& x, const auto& y) {
        return x.first != y.first ? x.first > y.first : x.second < y.second;
      });
      if (w.size() > 4) w.resize(4);
      float sum = 0.f;
      for (const auto& e : w) sum += e.first;
      std::vector<std::uint32_t> joints;
      std::vector<float> weights;
      for (const auto& e : w) {
        if (e.first >= 0.01f * sum) {
          joints.push_back(e.second);
          weights.push_back(e.first);
        }
      }
      model.skin.addVertex(joints, weights);
    }
  }
  normalizeSkinWeights(model.skin, model.source);
}

/// Skeleton whose bind pose has identity rotations: joint j sits at `positions[j]` (model
/// frame), so bind_local.translation is the offset from the parent.
inline Skeleton skeletonFromPositions(const std::vector<std::string>& names,
                                      const std::vector<int>& parents,
                                      const std::vector<Vec3d>& positions) {
  Skeleton s;
  for (std::size_t j = 0; j < names.size(); ++j) {
    Joint joint;
    joint.name = names[j];
    joint.parent = parents[j];
    const Vec3d offset = parents[j] < 0
                             ? positions[j]
                             : positions[j] - positions[static_cast<std::size_t>(parents[j])];
    joint.bind_local.translation = offset.cast<float>();
    s.joints.push_back(joint);
  }
  setInverseBindFromBindPose(s);
  return s;
}

/// Pose under authoring, in double precision: root translation (model frame) plus the local
/// rotation of every joint (identity = bind).
struct RigPose {
  Vec3d root = Vec3d::Zero();
  std::vector<Eigen::Quaterniond> local;
};

/// Forward kinematics of a bind-identity skeleton: global rotation and position per joint.
struct RigFrames {
  std::vector<Eigen::Quaterniond> rotation;
  std::vector<Vec3d> position;
};

inline RigFrames forwardKinematics(const Skeleton& s, const RigPose& pose) {
  RigFrames f;
  f.rotation.resize(s.size());
  f.position.resize(s.size());
  for (std::size_t j = 0; j < s.size(); ++j) {
    const int p = s.joints[j].parent;
    if (p < 0) {
      f.rotation[j] = pose.local[j];
      f.position[j] = pose.root;
    } else {
      const auto pi = static_cast<std::size_t>(p);
      f.rotation[j] = f.rotation[pi] * pose.local[j];
      f.position[j] =
          f.position[pi] + f.rotation[pi] * s.joints[j].bind_local.translation.cast<double>();
    }
  }
  return f;
}

/// Local joint poses of `pose` (bind translations, authored rotations, root translation).
inline std::vector<JointPose> jointPoses(const Skeleton& s, const RigPose& pose) {
  std::vector<JointPose> out = bindLocalPose(s);
  for (std::size_t j = 0; j < s.size(); ++j) {
    out[j].rotation = pose.local[j].normalized().cast<float>();
    if (s.joints[j].parent < 0) out[j].translation = pose.root.cast<float>();
  }
  return out;
}

/// Skinned vertices (model frame) of `pose`, with the same skinning the driver uses.
inline std::vector<Vec3f> skinPose(const SkinnedModel& model, const RigPose& pose) {
  const std::vector<JointPose> local = jointPoses(model.skeleton, pose);
  const std::vector<Affine3f> global = globalPose(model.skeleton, local);
  const std::vector<Affine3f> skinning = skinningMatrices(model.skeleton, global);
  std::vector<Vec3f> out(model.bind_mesh.vertexCount());
  skinVertices(model, skinning, out);
  return out;
}

/// Rotation taking the orthonormal pair (axis0, fwd0) onto (axis, fwd); fwd is first made
/// orthogonal to axis (it only has to point the right way).
inline Eigen::Quaterniond frameRotation(const Vec3d& axis0, const Vec3d& fwd0, const Vec3d& axis,
                                        const Vec3d& fwdHint) {
  const Vec3d a = axis.normalized();
  Vec3d f = fwdHint - fwdHint.dot(a) * a;
  if (f.norm() < 1e-9) f = a.unitOrthogonal();
  f.normalize();
  Eigen::Matrix3d from, to;
  from << axis0, fwd0, axis0.cross(fwd0);
  to << a, f, a.cross(f);
  return Eigen::Quaterniond(to * from.transpose()).normalized();
}

/// Smooth 0 -> 1 ramp on [0, 1] (zero slope at both ends, so phases join without jerks).
inline double smoothstep(double x) {
  x = std::clamp(x, 0.0, 1.0);
  return x * x * (3.0 - 2.0 * x);
}

/// Phase of `t` within [t0, t1] as a smooth 0..1 ramp.
inline double ramp(double t, double t0, double t1) {
  return smoothstep((t - t0) / (t1 - t0));
}

/// @brief Samples `pose(t)` (t in seconds of the 1x action) every `keyStep` seconds over
/// [0, duration] into a clip whose key times are divided by `speedFactor`: a 2x clip plays the
/// same poses in half the time. Every joint gets a rotation track, the root a translation
/// track too.
inline AnimationClip sampleClip(const Skeleton& s, const std::string& name, double duration,
                                double keyStep, double speedFactor,
                                const std::function<RigPose(double)>& pose) {
  AnimationClip clip;
  clip.name = name;
  clip.duration_seconds = duration / speedFactor;
  clip.channels.resize(s.size());
  for (std::size_t j = 0; j < s.size(); ++j) clip.channels[j].joint = static_cast<int>(j);
  const auto keys = static_cast<std::size_t>(std::ceil(duration / keyStep - 1e-9));
  std::vector<Eigen::Quaterniond> previous(s.size());
  for (std::size_t k = 0; k <= keys; ++k) {
    const double t = std::min(duration, static_cast<double>(k) * keyStep);
    const RigPose p = pose(t);
    const double keyTime = t / speedFactor;
    for (std::size_t j = 0; j < s.size(); ++j) {
      Eigen::Quaterniond q = p.local[j].normalized();
      // Keep consecutive keys in one hemisphere so that no slerp takes the long way.
      if (k > 0 && q.dot(previous[j]) < 0) q.coeffs() = -q.coeffs();
      previous[j] = q;
      clip.channels[j].rotation_keys.push_back({keyTime, q.cast<float>()});
      if (s.joints[j].parent < 0) {
        clip.channels[j].translation_keys.push_back({keyTime, p.root.cast<float>()});
      }
    }
  }
  return clip;
}

/// A number as a message shows it (shortest form: 0.45, 5, nan).
inline std::string numberText(double v) {
  std::ostringstream out;
  out << v;
  return out.str();
}

/// @throw ConfigError naming `path/key` and the value unless v is finite.
inline void requireFinite(double v, const std::string& path, const std::string& key) {
  if (!std::isfinite(v)) {
    throw ConfigError(path + "/" + key + " must be finite (is " + numberText(v) + ")");
  }
}

/// @throw ConfigError naming `path/key`, the value and the range unless lo <= v <= hi.
inline void requireRange(double v, double lo, double hi, const std::string& path,
                         const std::string& key) {
  if (!std::isfinite(v) || v < lo || v > hi) {
    throw ConfigError(path + "/" + key + " is " + numberText(v) + " (valid: " + numberText(lo) +
                      " to " + numberText(hi) + ")");
  }
}

}  // namespace il::drivers::detail
