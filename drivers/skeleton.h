#pragma once
/// @file
/// @brief Joint hierarchy, keyframed joint animation and pose evaluation (plain data + free
/// functions).
///
/// ## Frames
/// - **joint frame** of joint j: the frame its local transform maps out of.
/// - **parent frame**: the joint frame of `parent`, or the **model frame** for a root joint.
/// - **model frame**: the frame the whole character lives in (the file's scene root). Skinned
///   vertices are produced in it; a driver then applies its placement `worldFromModel`.
/// - **mesh frame**: the frame of the bind mesh's vertices (see skinned_mesh.h).
///
/// A local transform is `parentFromJoint = T * R * S` (translate, rotate, scale, applied to a
/// point right to left). The global pose is `modelFromJoint[j] = modelFromJoint[parent] *
/// parentFromJoint[j]`, and the skinning matrix of joint j is
/// `modelFromMesh[j] = modelFromJoint[j] * joint_from_mesh` (joint_from_mesh is the inverse
/// bind matrix). Joints are stored parents before children, so one forward pass evaluates the
/// hierarchy.

#include <cstddef>
#include <span>
#include <string>
#include <vector>

#include "il/core/types.h"

namespace il::drivers {

/// @brief Local transform of a joint as translation, rotation and scale (`T * R * S`).
struct JointPose {
  Vec3f translation = Vec3f::Zero();   ///< in the parent frame (m)
  Quatf rotation = Quatf::Identity();  ///< unit quaternion
  Vec3f scale = Vec3f::Ones();         ///< per-axis scale (1 = none)

  /// The transform as a matrix: parent frame from joint frame.
  Affine3f parentFromJoint() const;
};

/// @brief One joint of a skeleton.
struct Joint {
  std::string name;
  /// Index of the parent joint, smaller than this joint's index; -1 for a root.
  int parent = -1;
  /// Local transform when no animation channel drives the joint (the file's rest pose).
  JointPose bind_local;
  /// Inverse bind matrix: maps a bind-mesh point (mesh frame) into this joint's frame at the
  /// bind pose. Identity for joints no vertex is bound to.
  Affine3f joint_from_mesh = Affine3f::Identity();
};

/// @brief A joint hierarchy, parents stored before children.
struct Skeleton {
  std::vector<Joint> joints;

  std::size_t size() const { return joints.size(); }
  /// Index of the first joint named `name`, or -1.
  int find(const std::string& name) const;

  /// @brief Checks the hierarchy is usable.
  /// @param source what to name in the message (file path or rig name).
  /// @throw DataError when there is no joint, a parent index is not smaller than its child's
  ///        index (or below -1), a transform is not finite, a rotation is not unit length
  ///        (|q| outside 1 +- 1e-3) or a scale component is zero.
  void validate(const std::string& source) const;
};

/// A key of a translation or scale track: value at `time_seconds` of animation time.
struct VectorKey {
  double time_seconds = 0.0;
  Vec3f value = Vec3f::Zero();
};

/// A key of a rotation track (unit quaternion).
struct RotationKey {
  double time_seconds = 0.0;
  Quatf value = Quatf::Identity();
};

/// @brief Keyed local transform of one joint. Each component has its own key times
/// (strictly increasing). An empty track keeps that component of the joint's bind_local.
struct JointChannel {
  int joint = -1;
  std::vector<VectorKey> translation_keys;
  std::vector<RotationKey> rotation_keys;
  std::vector<VectorKey> scale_keys;
};

/// @brief An animation: channels for some joints; joints without a channel keep bind_local.
struct AnimationClip {
  std::string name;
  /// Length of the clip (s); animation time runs over [0, duration_seconds].
  double duration_seconds = 0.0;
  /// At most one channel per joint.
  std::vector<JointChannel> channels;

  /// @brief Checks the clip against its skeleton.
  /// @param source what to name in the message (file path and clip).
  /// @throw DataError when the duration is negative or not finite, a channel's joint index is
  ///        out of range or repeated, a key time or value is not finite (NaN keys), key times
  ///        are not strictly increasing, or a rotation key is zero.
  void validate(const Skeleton& skeleton, const std::string& source) const;
};

/// Every joint at its bind_local transform.
std::vector<JointPose> bindLocalPose(const Skeleton& skeleton);

/// @brief Local pose of every joint at animation time `timeSeconds`.
///
/// Per track: linear interpolation of translation and scale, shortest-arc slerp of rotation
/// between the two keys that bracket t; the first/last key value before/after the key range
/// (clamped, never extrapolated). Joints without a channel, and empty tracks, keep bind_local.
/// @param out one pose per joint (size = skeleton.size()).
void sampleLocalPose(const Skeleton& skeleton, const AnimationClip& clip, double timeSeconds,
                     std::span<JointPose> out);
/// Convenience overload returning the poses.
std::vector<JointPose> sampleLocalPose(const Skeleton& skeleton, const AnimationClip& clip,
                                       double timeSeconds);

/// @brief Global pose: `modelFromJoint[j]` for every joint, from local poses (one per joint).
/// Composed in double precision so that deep chains (a 60-joint hand or spine) lose no
/// accuracy before the result is stored as floats.
std::vector<Affine3f> globalPose(const Skeleton& skeleton, std::span<const JointPose> local);

/// @brief Skinning matrices `modelFromMesh[j] = modelFromJoint[j] * joints[j].joint_from_mesh`.
/// At the bind pose (modelFromJoint = inverse of joint_from_mesh) every one is the identity.
std::vector<Affine3f> skinningMatrices(const Skeleton& skeleton,
                                       std::span<const Affine3f> modelFromJoint);

/// @brief Sets every joint's joint_from_mesh to the inverse of its global bind pose, i.e. the
/// mesh frame is the model frame at the bind pose. Procedural rigs and generated bodies use
/// this; loaded files keep the file's inverse bind matrices.
void setInverseBindFromBindPose(Skeleton& skeleton);

}  // namespace il::drivers
