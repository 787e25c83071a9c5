#pragma once
/// @file
/// @brief Loading skinned, animated characters (glTF 2.0, FBX, Collada, DirectX .x, BVH and
/// whatever else Assimp reads) into a SkinnedModel; generated bodies for bare skeletons.
///
/// Rules (docs/animation.md has the full text):
/// - **Skeleton** = every node of the file's scene graph, in depth-first order (parents first),
///   with its rest transform decomposed into translation/rotation/scale. Bones are matched to
///   nodes by name; a bone naming no node, or several, is a DataError.
/// - **Bind mesh** = all triangles of all meshes of the file merged. A mesh with bones keeps
///   its vertices (the model frame at the bind pose, as glTF prescribes and Assimp's bone
///   offset matrices assume); a mesh without bones is moved into the model frame by its
///   node's rest transform and bound rigidly to that node, so it follows the node's
///   animation (rigid-body animations, as in Collada or FBX files without skins).
/// - **Clips**: key times are converted from ticks to seconds (ticks per second 0 means 25,
///   Assimp's convention). Split clips are merged: see mergeSplitClips().
/// - **Bare skeletons** (BVH, or any file whose only mesh is Assimp's placeholder skeleton
///   mesh): a generated body, see generateBoneBody().
/// - Units are the file's (metres if the file says so, BVH often centimetres or inches): the
///   scene applies a scale through the driver's placement.

#include <string>
#include <vector>

#include "il/drivers/skinned_mesh.h"

namespace il::drivers {

/// @brief How a body is generated for a skeleton without a skin: one capsule per bone.
struct BoneBodySettings {
  /// Capsule radius as a fraction of the bone length (a bone runs from a joint's origin to
  /// its child's origin).
  float radius_ratio = 0.12f;
  /// Lower bound of the radius as a fraction of the skeleton's bind-pose extent (diagonal of
  /// the joint origins' bounding box), so that short bones (fingers, toes) stay visible and
  /// carry particles: radius = max(radius_ratio * length, min_radius_ratio_of_extent * extent).
  float min_radius_ratio_of_extent = 0.01f;
  /// Segments around a capsule (>= 3) and rings per hemisphere (>= 1).
  int segments = 12;
  int hemisphere_rings = 3;

  /// @throw ConfigError naming `path` + field and the value when a ratio is not finite and
  ///        positive or a count is too small.
  void validate(const std::string& path = "/body") const;
};

/// @brief Options of loadSkinnedModel().
struct AnimationLoadOptions {
  /// Merge clips that animate disjoint sets of joints (see mergeSplitClips()).
  bool merge_split_clips = true;
  /// Body generated for bare skeletons.
  BoneBodySettings body;

  /// @throw ConfigError naming the field.
  void validate(const std::string& path = "/load") const;
};

/// @brief Loads a skinned and/or animated model.
/// @param path the file; its extension selects the format.
/// @return a validated model (SkinnedModel::validate) whose `source` is `path`; `clips` is
///         empty when the file has no animation.
/// @throw IoError naming the file when it cannot be opened or parsed (truncated, not a model).
/// @throw DataError naming the file when it has no triangles and no skeleton, a bone names no
///        node or several, a weight refers to a missing vertex, a skinned mesh leaves
///        vertices unweighted, a channel names no node, or keys are NaN / out of order.
/// @throw ConfigError from options.validate().
SkinnedModel loadSkinnedModel(const std::string& path, const AnimationLoadOptions& options = {});

/// @brief Merges clips that a file split by joint.
///
/// Some exporters write one clip per joint (or per channel). Going through the clips in file
/// order, a clip is merged into the group before it when the joint sets of the two do not
/// overlap and neither is empty; otherwise it starts a new group. A merged clip keeps the
/// first clip's name (names of the others are appended after '+', at most 3, then "+...")
/// and the longest duration. Clips that share a joint (e.g. "walk" and "run" of one
/// character) stay separate.
std::vector<AnimationClip> mergeSplitClips(std::vector<AnimationClip> clips);

/// @brief Replaces the model's mesh and weights by a generated body: for every joint with a
/// parent and a bone length > 0, a capsule from the parent's origin to the joint's origin at
/// the bind pose, bound rigidly to the parent joint (the bone turns with its parent). Joint
/// inverse binds are set from the bind pose (setInverseBindFromBindPose).
/// @throw DataError naming model.source when no bone has a length > 0.
void generateBoneBody(SkinnedModel& model, const BoneBodySettings& settings = {});

}  // namespace il::drivers
