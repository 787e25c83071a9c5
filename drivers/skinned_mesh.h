#pragma once
/// @file
/// @brief A skinned character (bind mesh, skeleton, skin weights, clips) and linear blend
/// skinning.
///
/// Frames are those of drivers/skeleton.h: bind-mesh vertices are in the mesh frame, skinned
/// vertices in the model frame: `x_model = sum_k w_k * modelFromMesh[j_k] * x_mesh`.

#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "il/core/mesh.h"
#include "il/core/types.h"
#include "il/drivers/skeleton.h"

namespace il::drivers {

/// @brief Skin weights of every vertex as CSR: the influences of vertex v are entries
/// [offsets[v], offsets[v+1]) of `joints` and `weights`.
struct SkinWeights {
  std::vector<std::uint32_t> offsets{0};  ///< vertexCount + 1 entries, offsets[0] = 0
  std::vector<std::uint32_t> joints;      ///< joint index of each influence
  std::vector<float> weights;             ///< weight of each influence, > 0, per vertex sum 1

  std::size_t vertexCount() const { return offsets.empty() ? 0 : offsets.size() - 1; }
  /// Appends a vertex with the given influences (not normalised here).
  void addVertex(std::span<const std::uint32_t> vertexJoints, std::span<const float> vertexWeights);
  /// Appends a vertex bound rigidly (weight 1) to `joint`.
  void addRigidVertex(std::uint32_t joint);

  /// @brief Checks the table against a mesh and skeleton.
  /// @param source what to name in the message.
  /// @throw DataError when the CSR shape is wrong, the vertex count differs from
  ///        `vertexCount`, a joint index is out of range, a weight is not finite or not
  ///        positive, a vertex has no influence, or a vertex's weights do not sum to 1 within
  ///        1e-4.
  void validate(std::size_t vertexCount, std::size_t jointCount, const std::string& source) const;
};

/// @brief Drops influences with weight <= 0 and scales each vertex's weights to sum to 1.
/// @throw DataError naming `source` and the vertex when a vertex has no positive, finite
///        weight left (an unbound vertex cannot be skinned).
void normalizeSkinWeights(SkinWeights& skin, const std::string& source);

/// @brief A character ready to animate.
struct SkinnedModel {
  /// The mesh at the bind pose (mesh frame, in the file's units).
  TriangleMesh bind_mesh;
  Skeleton skeleton;
  /// One entry per bind-mesh vertex.
  SkinWeights skin;
  /// Animations; may be empty for a model that only has a rest pose.
  std::vector<AnimationClip> clips;
  /// Where it came from (file path or rig name), for messages.
  std::string source;
  /// What the file says of its own frame, where its format records it (FBX's
  /// GlobalSettings: UnitScaleFactor and UpAxis); 0 where it does not. Assimp already
  /// brings Collada to metres and +y up, and glTF is metres and +y up by specification.
  double file_metres_per_unit = 0.0;
  char file_up_axis = 0;  ///< 'x', 'y' or 'z' (the positive axis), or 0

  /// @brief Validates mesh, skeleton, weights and every clip.
  /// @throw DataError naming `source` and what is wrong.
  void validate() const;
};

/// @brief Picks a clip by name, or by index when `name` is empty.
/// @param path JSON path of the setting, for the message (e.g. "/drivers/0/clip").
/// @throw ConfigError naming the path, the value and listing the clips the model has (or
///        saying that it has none).
std::size_t selectClip(const SkinnedModel& model, const std::string& name, std::size_t index,
                       const std::string& path);

/// @brief Linear blend skinning of every bind-mesh vertex (TBB-parallel over vertices; each
/// output depends only on its own vertex, so the result is the same at any thread count).
/// @param modelFromMesh one skinning matrix per joint (skinningMatrices()).
/// @param outModel receives bind_mesh.vertexCount() model-frame positions.
void skinVertices(const SkinnedModel& model, std::span<const Affine3f> modelFromMesh,
                  std::span<Vec3f> outModel);

/// @brief Skins only the listed vertices: outModel[i] = skinned position of vertices[i].
/// A driver with 2,000 surface points needs at most 6,000 corners of a 50k-vertex body.
void skinVertexSubset(const SkinnedModel& model, std::span<const Affine3f> modelFromMesh,
                      std::span<const std::uint32_t> vertices, std::span<Vec3f> outModel);

/// Pass as a clip index to pose the model at its bind pose (joints at bind_local).
inline constexpr std::size_t kBindPose = static_cast<std::size_t>(-1);

/// @brief Convenience: the skinned mesh (model frame) of clip `clipIndex` at animation time
/// `timeSeconds`, or at the bind pose for kBindPose.
/// @throw ConfigError when clipIndex is neither kBindPose nor a clip of the model.
TriangleMesh poseMesh(const SkinnedModel& model, std::size_t clipIndex, double timeSeconds);

}  // namespace il::drivers
