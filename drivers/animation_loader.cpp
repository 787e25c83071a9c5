// Assimp scene -> SkinnedModel. Assimp stays in this file (CONVENTIONS: heavy headers only in
// .cpp files); the rules are documented in animation_loader.h and docs/animation.md.

#include "il/drivers/animation_loader.h"

#include <assimp/material.h>
#include <assimp/postprocess.h>
#include <assimp/scene.h>

#include <assimp/Importer.hpp>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <string>
#include <unordered_map>
#include <vector>

#include "il/core/error.h"

namespace il::drivers {

namespace {

using Affine3d = Eigen::Affine3d;

Affine3d toEigen(const aiMatrix4x4& m) {
  Affine3d out = Affine3d::Identity();
  // aiMatrix4x4 is row-major with the translation in the last column (a4, b4, c4), i.e. the
  // same column-vector convention as Eigen.
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 4; ++c) out.matrix()(r, c) = static_cast<double>(m[r][c]);
  }
  return out;
}

JointPose decompose(const aiMatrix4x4& m) {
  aiVector3D scaling, position;
  aiQuaternion rotation;
  m.Decompose(scaling, rotation, position);
  JointPose pose;
  pose.translation = Vec3f(position.x, position.y, position.z);
  pose.rotation = Quatf(rotation.w, rotation.x, rotation.y, rotation.z).normalized();
  pose.scale = Vec3f(scaling.x, scaling.y, scaling.z);
  return pose;
}

bool nearlyEqual(const Affine3d& a, const Affine3d& b) {
  const double scale =
      std::max(1.0, std::max(a.matrix().cwiseAbs().maxCoeff(), b.matrix().cwiseAbs().maxCoeff()));
  return (a.matrix() - b.matrix()).cwiseAbs().maxCoeff() <= 1e-4 * scale;
}

/// Assimp's BVH (and MD5/skeleton-only) importers add a placeholder stick mesh with this
/// material so that viewers show something; we replace it by a proper generated body.
bool isAssimpSkeletonPlaceholder(const aiScene& scene, const aiMesh& mesh) {
  if (mesh.mMaterialIndex >= scene.mNumMaterials) return false;
  aiString name;
  if (scene.mMaterials[mesh.mMaterialIndex]->Get(AI_MATKEY_NAME, name) != AI_SUCCESS) return false;
  return std::string(name.C_Str()) == "SkeletonMaterial";
}

class SceneConverter {
 public:
  SceneConverter(const aiScene& scene, std::string source)
      : scene_(scene), source_(std::move(source)) {}

  SkinnedModel convert(const AnimationLoadOptions& options) {
    model_.source = source_;
    addNode(*scene_.mRootNode, -1);
    restModelFromJoint_ = globalPose(model_.skeleton, bindLocalPose(model_.skeleton));
    referenceSet_.assign(model_.skeleton.size(), 0);
    for (std::size_t j = 0; j < nodes_.size(); ++j) {
      for (unsigned k = 0; k < nodes_[j]->mNumMeshes; ++k) {
        const unsigned index = nodes_[j]->mMeshes[k];
        if (index >= scene_.mNumMeshes) {
          throw DataError(source_ + ": node '" + model_.skeleton.joints[j].name +
                          "' refers to missing mesh " + std::to_string(index));
        }
        const aiMesh& mesh = *scene_.mMeshes[index];
        if (isAssimpSkeletonPlaceholder(scene_, mesh)) continue;
        addMesh(mesh, j);
      }
    }
    for (unsigned a = 0; a < scene_.mNumAnimations; ++a) addClip(*scene_.mAnimations[a], a);
    if (options.merge_split_clips) model_.clips = mergeSplitClips(std::move(model_.clips));

    if (model_.bind_mesh.triangles.empty()) {
      if (model_.skeleton.size() < 2) {
        throw DataError(source_ + ": the file has no triangles and no skeleton to animate");
      }
      generateBoneBody(model_, options.body);
    } else {
      normalizeSkinWeights(model_.skin, source_);
    }
    model_.validate();
    return std::move(model_);
  }

 private:
  void addNode(const aiNode& node, int parent) {
    Joint joint;
    joint.name = node.mName.C_Str();
    joint.parent = parent;
    joint.bind_local = decompose(node.mTransformation);
    const int index = static_cast<int>(model_.skeleton.joints.size());
    model_.skeleton.joints.push_back(std::move(joint));
    nodes_.push_back(&node);
    byName_[node.mName.C_Str()].push_back(index);
    for (unsigned c = 0; c < node.mNumChildren; ++c) addNode(*node.mChildren[c], index);
  }

  /// The joint a bone or channel names; DataError when no node or several carry the name.
  int jointNamed(const std::string& name, const std::string& what) const {
    const auto it = byName_.find(name);
    if (it == byName_.end()) {
      throw DataError(source_ + ": " + what + " '" + name + "' names no node of the file");
    }
    if (it->second.size() > 1) {
      throw DataError(source_ + ": " + what + " '" + name + "' is ambiguous: " +
                      std::to_string(it->second.size()) + " nodes carry that name");
    }
    return it->second.front();
  }

  /// A joint whose inverse bind is `jointFromMesh`: the joint itself when it has none yet or
  /// the same one, else a helper child joint with identity local transform (it moves exactly
  /// like `joint`) that carries the other inverse bind. Meshes of one file may bind the same
  /// bone with different matrices (each in its own mesh frame).
  std::uint32_t jointWithInverseBind(int joint, const Affine3d& jointFromMesh) {
    Joint& j = model_.skeleton.joints[static_cast<std::size_t>(joint)];
    if (!referenceSet_[static_cast<std::size_t>(joint)]) {
      j.joint_from_mesh = jointFromMesh.cast<float>();
      referenceSet_[static_cast<std::size_t>(joint)] = 1;
      return static_cast<std::uint32_t>(joint);
    }
    if (nearlyEqual(j.joint_from_mesh.cast<double>(), jointFromMesh)) {
      return static_cast<std::uint32_t>(joint);
    }
    for (std::size_t h = nodes_.size(); h < model_.skeleton.size(); ++h) {
      const Joint& helper = model_.skeleton.joints[h];
      if (helper.parent == joint &&
          nearlyEqual(helper.joint_from_mesh.cast<double>(), jointFromMesh)) {
        return static_cast<std::uint32_t>(h);
      }
    }
    Joint helper;
    helper.name = j.name + "#bind" + std::to_string(model_.skeleton.size());
    helper.parent = joint;
    helper.joint_from_mesh = jointFromMesh.cast<float>();
    model_.skeleton.joints.push_back(std::move(helper));
    referenceSet_.push_back(1);
    return static_cast<std::uint32_t>(model_.skeleton.size() - 1);
  }

  void addMesh(const aiMesh& mesh, std::size_t node) {
    const std::string meshLabel = "mesh '" + std::string(mesh.mName.C_Str()) + "'";
    const auto base = static_cast<std::uint32_t>(model_.bind_mesh.vertices.size());
    std::size_t triangles = 0;
    for (unsigned f = 0; f < mesh.mNumFaces; ++f) {
      const aiFace& face = mesh.mFaces[f];
      if (face.mNumIndices != 3) continue;  // points and lines carry no surface
      for (unsigned k = 0; k < 3; ++k) {
        if (face.mIndices[k] >= mesh.mNumVertices) {
          throw DataError(source_ + ": " + meshLabel + " face " + std::to_string(f) +
                          " refers to missing vertex " + std::to_string(face.mIndices[k]));
        }
      }
      model_.bind_mesh.triangles.push_back(
          {base + face.mIndices[0], base + face.mIndices[1], base + face.mIndices[2]});
      ++triangles;
    }
    if (triangles == 0) return;

    // modelFromThisMesh maps this mesh's vertices into the merged bind mesh's frame.
    Affine3d modelFromThisMesh = Affine3d::Identity();
    std::vector<std::vector<std::pair<std::uint32_t, float>>> influences(mesh.mNumVertices);
    if (mesh.mNumBones == 0) {
      // A rigid part: placed by its node's rest transform, bound to that node.
      modelFromThisMesh = restModelFromJoint_[node].cast<double>();
      const std::uint32_t joint =
          jointWithInverseBind(static_cast<int>(node), modelFromThisMesh.inverse(Eigen::Affine));
      for (auto& list : influences) list.push_back({joint, 1.f});
    } else {
      std::vector<int> boneJoints(mesh.mNumBones);
      std::vector<Affine3d> offsets(mesh.mNumBones);
      bool haveFrame = false;
      for (unsigned b = 0; b < mesh.mNumBones; ++b) {
        const aiBone& bone = *mesh.mBones[b];
        boneJoints[b] = jointNamed(bone.mName.C_Str(), meshLabel + " bone");
        offsets[b] = toEigen(bone.mOffsetMatrix);
        if (!offsets[b].matrix().allFinite()) {
          throw DataError(source_ + ": " + meshLabel + " bone '" + bone.mName.C_Str() +
                          "' has a non-finite offset matrix");
        }
        // The first bone already bound by an earlier mesh fixes how this mesh's frame sits
        // in the merged frame: IB_ref * y = O * x  =>  y = IB_ref^-1 * O * x.
        const auto j = static_cast<std::size_t>(boneJoints[b]);
        if (!haveFrame && referenceSet_[j]) {
          modelFromThisMesh =
              model_.skeleton.joints[j].joint_from_mesh.cast<double>().inverse(Eigen::Affine) *
              offsets[b];
          haveFrame = true;
        }
      }
      if (!haveFrame) {
        // No bone of this mesh is bound yet: place the mesh where its most weighted bone puts
        // it at the file's rest pose, so that the bind mesh is the rest-pose shape whenever
        // the rest pose is the bind pose (X, FBX, BVH), and a plausible one otherwise.
        unsigned dominant = 0;
        double best = -1.0;
        for (unsigned b = 0; b < mesh.mNumBones; ++b) {
          double total = 0.0;
          for (unsigned w = 0; w < mesh.mBones[b]->mNumWeights; ++w) {
            total += mesh.mBones[b]->mWeights[w].mWeight;
          }
          if (total > best) {
            best = total;
            dominant = b;
          }
        }
        const Affine3d candidate =
            restModelFromJoint_[static_cast<std::size_t>(boneJoints[dominant])].cast<double>() *
            offsets[dominant];
        const double det = candidate.linear().determinant();
        if (candidate.matrix().allFinite() && std::abs(det) > 1e-12) modelFromThisMesh = candidate;
      }
      const Affine3d meshFromModel = modelFromThisMesh.inverse(Eigen::Affine);
      for (unsigned b = 0; b < mesh.mNumBones; ++b) {
        const aiBone& bone = *mesh.mBones[b];
        const std::uint32_t joint = jointWithInverseBind(boneJoints[b], offsets[b] * meshFromModel);
        for (unsigned w = 0; w < bone.mNumWeights; ++w) {
          const aiVertexWeight& vw = bone.mWeights[w];
          if (vw.mVertexId >= mesh.mNumVertices) {
            throw DataError(source_ + ": " + meshLabel + " bone '" + bone.mName.C_Str() +
                            "' weights missing vertex " + std::to_string(vw.mVertexId));
          }
          if (!std::isfinite(vw.mWeight) || vw.mWeight < 0.f) {
            throw DataError(source_ + ": " + meshLabel + " bone '" + bone.mName.C_Str() +
                            "' has weight " + std::to_string(vw.mWeight) + " on vertex " +
                            std::to_string(vw.mVertexId));
          }
          if (vw.mWeight > 0.f) influences[vw.mVertexId].push_back({joint, vw.mWeight});
        }
      }
      for (unsigned v = 0; v < mesh.mNumVertices; ++v) {
        if (influences[v].empty()) {
          throw DataError(source_ + ": " + meshLabel + " vertex " + std::to_string(v) +
                          " has no bone weight (a skinned mesh must weight every vertex)");
        }
      }
    }

    for (unsigned v = 0; v < mesh.mNumVertices; ++v) {
      const aiVector3D& p = mesh.mVertices[v];
      const Vec3d x = modelFromThisMesh * Vec3d(p.x, p.y, p.z);
      model_.bind_mesh.vertices.push_back(x.cast<float>());
      std::vector<std::uint32_t> joints;
      std::vector<float> weights;
      for (const auto& [j, w] : influences[v]) {
        joints.push_back(j);
        weights.push_back(w);
      }
      model_.skin.addVertex(joints, weights);
    }
  }

  template <class AiKey, class Key, class Convert>
  std::vector<Key> convertKeys(const AiKey* keys, unsigned count, double ticksPerSecond,
                               Convert convert) const {
    std::vector<Key> out;
    out.reserve(count);
    for (unsigned k = 0; k < count; ++k) {
      const double t = keys[k].mTime / ticksPerSecond;
      // Exporters repeat a key time now and then; the first key at a time wins. Keys that
      // go back in time are an error (reported by AnimationClip::validate).
      if (!out.empty() && t == out.back().time_seconds) continue;
      out.push_back({t, convert(keys[k].mValue)});
    }
    return out;
  }

  void addClip(const aiAnimation& anim, unsigned index) {
    AnimationClip clip;
    clip.name = anim.mName.length > 0 ? anim.mName.C_Str() : "clip" + std::to_string(index);
    // Assimp's convention: 0 ticks per second means "not given", to be read as 25.
    const double tps = anim.mTicksPerSecond > 0.0 ? anim.mTicksPerSecond : 25.0;
    clip.duration_seconds = anim.mDuration / tps;
    const auto vec = [](const aiVector3D& v) { return Vec3f(v.x, v.y, v.z); };
    const auto quat = [](const aiQuaternion& q) { return Quatf(q.w, q.x, q.y, q.z); };
    for (unsigned c = 0; c < anim.mNumChannels; ++c) {
      const aiNodeAnim& ch = *anim.mChannels[c];
      JointChannel channel;
      const std::string label = "clip '" + clip.name + "' channel";
      channel.joint = jointNamed(ch.mNodeName.C_Str(), label);
      channel.translation_keys =
          convertKeys<aiVectorKey, VectorKey>(ch.mPositionKeys, ch.mNumPositionKeys, tps, vec);
      channel.rotation_keys =
          convertKeys<aiQuatKey, RotationKey>(ch.mRotationKeys, ch.mNumRotationKeys, tps, quat);
      channel.scale_keys =
          convertKeys<aiVectorKey, VectorKey>(ch.mScalingKeys, ch.mNumScalingKeys, tps, vec);
      clip.channels.push_back(std::move(channel));
    }
    model_.clips.push_back(std::move(clip));
  }

  const aiScene& scene_;
  std::string source_;
  SkinnedModel model_;
  std::vector<const aiNode*> nodes_;  // joint index -> node (helper joints have none)
  std::unordered_map<std::string, std::vector<int>> byName_;
  std::vector<Affine3f> restModelFromJoint_;
  std::vector<char> referenceSet_;  // joint already carries an inverse bind
};

/// FBX files record their unit (UnitScaleFactor: centimetres per unit) and up axis
/// (UpAxis 0/1/2 = x/y/z, UpAxisSign) in GlobalSettings, which Assimp hands over as scene
/// metadata without applying them. Other formats leave both 0 (see SkinnedModel).
void readFileFrame(const aiScene& scene, const std::string& path, SkinnedModel& model) {
  const aiMetadata* meta = scene.mMetaData;
  if (meta == nullptr) return;
  double unitScale = 0.0;
  float unitScaleFloat = 0.0f;
  if (meta->Get("UnitScaleFactor", unitScale) || meta->Get("UnitScaleFactor", unitScaleFloat)) {
    if (unitScale == 0.0) unitScale = unitScaleFloat;
    if (!std::isfinite(unitScale) || unitScale <= 0.0)
      throw DataError(path + ": UnitScaleFactor is " + std::to_string(unitScale) +
                      " (must be a positive number of centimetres)");
    model.file_metres_per_unit = unitScale * 0.01;
  }
  std::int32_t axis = -1, sign = 1;
  if (meta->Get("UpAxis", axis)) {
    meta->Get("UpAxisSign", sign);
    if (axis < 0 || axis > 2)
      throw DataError(path + ": UpAxis is " + std::to_string(axis) + " (must be 0, 1 or 2)");
    if (sign < 0)  // a file whose up is a negative axis; rare enough to ask for a rotation
      throw DataError(path + ": its up axis is -" + std::string(1, char('x' + axis)) +
                      " (UpAxisSign -1); give the driver \"up\" and a \"transform\" rotation");
    model.file_up_axis = char('x' + axis);
  }
}

}  // namespace

SkinnedModel loadSkinnedModel(const std::string& path, const AnimationLoadOptions& options) {
  options.validate("/load");
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) {
    throw IoError(path + ": no such file");
  }
  Assimp::Importer importer;
  // FBX pivots would otherwise become extra "$AssimpFbx$" nodes between a bone and its parent;
  // folding them keeps one joint per bone.
  importer.SetPropertyBool(AI_CONFIG_IMPORT_FBX_PRESERVE_PIVOTS, false);
  const unsigned flags =
      aiProcess_Triangulate | aiProcess_JoinIdenticalVertices | aiProcess_ValidateDataStructure;
  const aiScene* scene = nullptr;
  try {
    scene = importer.ReadFile(path, flags);
  } catch (const std::exception& e) {
    throw IoError(path + ": cannot read animation file: " + e.what());
  }
  if (scene == nullptr || scene->mRootNode == nullptr) {
    throw IoError(path + ": cannot read animation file: " + importer.GetErrorString());
  }
  SkinnedModel model = SceneConverter(*scene, path).convert(options);
  readFileFrame(*scene, path, model);
  return model;
}

}  // namespace il::drivers
