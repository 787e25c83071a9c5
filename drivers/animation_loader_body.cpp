// The Assimp-free half of animation loading: option checks, split-clip merging and the
// generated capsule body for bare skeletons. Kept apart from animation_loader.cpp so that the
// rules can be tested on synthetic data and used by procedural rigs.

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>
#include <vector>

#include "il/core/error.h"
#include "il/drivers/animation_loader.h"

namespace il::drivers {

namespace {

bool positiveFinite(float x) {
  return std::isfinite(x) && x > 0.f;
}

std::vector<int> channelJoints(const AnimationClip& clip) {
  std::vector<int> joints;
  for (const JointChannel& ch : clip.channels) joints.push_back(ch.joint);
  std::sort(joints.begin(), joints.end());
  return joints;
}

bool disjoint(const std::vector<int>& a, const std::vector<int>& b) {
  std::size_t i = 0, j = 0;
  while (i < a.size() && j < b.size()) {
    if (a[i] == b[j]) return false;
    if (a[i] < b[j]) {
      ++i;
    } else {
      ++j;
    }
  }
  return true;
}

/// Appends a capsule around the segment a-b (radius r) to `mesh`, every new vertex bound
/// rigidly to `joint`. Poles, then `rings` rings per hemisphere of `segments` vertices.
void appendCapsule(TriangleMesh& mesh, SkinWeights& skin, const Vec3f& a, const Vec3f& b, float r,
                   int segments, int rings, std::uint32_t joint) {
  const Vec3f d = (b - a).normalized();
  // Any unit vector not parallel to d spans the ring plane with d x u.
  const Vec3f helper = std::abs(d.x()) < 0.9f ? Vec3f::UnitX() : Vec3f::UnitY();
  const Vec3f u = d.cross(helper).normalized();
  const Vec3f w = d.cross(u);  // u x w = d: rings run counter-clockwise seen from b
  const auto base = static_cast<std::uint32_t>(mesh.vertices.size());
  constexpr float kHalfPi = std::numbers::pi_v<float> / 2;

  mesh.vertices.push_back(a - r * d);  // bottom pole
  for (int k = 0; k < 2 * rings; ++k) {
    // rings 0..rings-1 on the bottom hemisphere up to its equator, then the top one
    const bool top = k >= rings;
    const float phi = top ? kHalfPi * (k - rings) / rings : -kHalfPi + kHalfPi * (k + 1) / rings;
    const Vec3f& centre = top ? b : a;
    for (int s = 0; s < segments; ++s) {
      const float theta = 2.f * std::numbers::pi_v<float> * s / segments;
      const Vec3f radial = std::cos(theta) * u + std::sin(theta) * w;
      mesh.vertices.push_back(centre + r * (std::cos(phi) * radial + std::sin(phi) * d));
    }
  }
  mesh.vertices.push_back(b + r * d);  // top pole

  const auto S = static_cast<std::uint32_t>(segments);
  const auto ringStart = [&](int k) { return base + 1 + static_cast<std::uint32_t>(k) * S; };
  const std::uint32_t topPole = ringStart(2 * rings);
  for (std::uint32_t s = 0; s < S; ++s) {
    const std::uint32_t s1 = (s + 1) % S;
    mesh.triangles.push_back({base, ringStart(0) + s1, ringStart(0) + s});
    for (int k = 0; k + 1 < 2 * rings; ++k) {
      const std::uint32_t lo = ringStart(k), hi = ringStart(k + 1);
      mesh.triangles.push_back({lo + s, lo + s1, hi + s1});
      mesh.triangles.push_back({lo + s, hi + s1, hi + s});
    }
    const std::uint32_t last = ringStart(2 * rings - 1);
    mesh.triangles.push_back({last + s, last + s1, topPole});
  }
  for (std::uint32_t v = base; v < mesh.vertices.size(); ++v) skin.addRigidVertex(joint);
}

}  // namespace

void BoneBodySettings::validate(const std::string& path) const {
  if (!positiveFinite(radius_ratio)) {
    throw ConfigError(path + "/radius_ratio must be finite and positive, got " +
                      std::to_string(radius_ratio));
  }
  if (!std::isfinite(min_radius_ratio_of_extent) || min_radius_ratio_of_extent < 0.f) {
    throw ConfigError(path + "/min_radius_ratio_of_extent must be finite and >= 0, got " +
                      std::to_string(min_radius_ratio_of_extent));
  }
  if (segments < 3) {
    throw ConfigError(path + "/segments must be >= 3, got " + std::to_string(segments));
  }
  if (hemisphere_rings < 1) {
    throw ConfigError(path + "/hemisphere_rings must be >= 1, got " +
                      std::to_string(hemisphere_rings));
  }
}

void AnimationLoadOptions::validate(const std::string& path) const {
  body.validate(path + "/body");
}

std::vector<AnimationClip> mergeSplitClips(std::vector<AnimationClip> clips) {
  std::vector<AnimationClip> out;
  std::vector<int> groupJoints;
  int mergedNames = 0;
  for (AnimationClip& clip : clips) {
    const std::vector<int> joints = channelJoints(clip);
    if (!out.empty() && !joints.empty() && !groupJoints.empty() && disjoint(groupJoints, joints)) {
      AnimationClip& group = out.back();
      if (mergedNames < 3) {
        group.name += "+" + clip.name;
      } else if (mergedNames == 3) {
        group.name += "+...";
      }
      ++mergedNames;
      group.duration_seconds = std::max(group.duration_seconds, clip.duration_seconds);
      for (JointChannel& ch : clip.channels) group.channels.push_back(std::move(ch));
      groupJoints.insert(groupJoints.end(), joints.begin(), joints.end());
      std::sort(groupJoints.begin(), groupJoints.end());
    } else {
      out.push_back(std::move(clip));
      groupJoints = joints;
      mergedNames = 0;
    }
  }
  return out;
}

void generateBoneBody(SkinnedModel& model, const BoneBodySettings& settings) {
  settings.validate("/body");
  Skeleton& skeleton = model.skeleton;
  const std::vector<Affine3f> modelFromJoint = globalPose(skeleton, bindLocalPose(skeleton));
  Aabb extentBox;
  for (const Affine3f& m : modelFromJoint) extentBox.extend(m.translation());
  const float extent = extentBox.isEmpty() ? 0.f : extentBox.diagonal().norm();

  TriangleMesh mesh;
  SkinWeights skin;
  for (std::size_t j = 0; j < skeleton.size(); ++j) {
    const int p = skeleton.joints[j].parent;
    if (p < 0) continue;
    const Vec3f a = modelFromJoint[static_cast<std::size_t>(p)].translation();
    const Vec3f b = modelFromJoint[j].translation();
    const float length = (b - a).norm();
    // A bone shorter than a millionth of the figure is a coincident helper joint (BVH files
    // put some joints at their parent's origin): no capsule, its neighbours cover it.
    if (!(length > 1e-6f * std::max(extent, 1e-30f))) continue;
    const float r =
        std::max(settings.radius_ratio * length, settings.min_radius_ratio_of_extent * extent);
    appendCapsule(mesh, skin, a, b, r, settings.segments, settings.hemisphere_rings,
                  static_cast<std::uint32_t>(p));
  }
  if (mesh.triangles.empty()) {
    throw DataError(model.source +
                    ": cannot generate a body, the skeleton has no bone of non-zero length");
  }
  // The capsules are built in the model frame at the bind pose, so that frame is the mesh
  // frame and the inverse binds are the inverse global bind transforms.
  setInverseBindFromBindPose(skeleton);
  model.bind_mesh = std::move(mesh);
  model.skin = std::move(skin);
}

}  // namespace il::drivers
