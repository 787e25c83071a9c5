#include "il/drivers/skinned_mesh.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "il/core/error.h"

namespace il::drivers {

namespace {

/// Linear blend skinning of one vertex: the weighted sum of its skinning matrices applied to
/// the point. Blending the 4x4 matrices first and transforming once is the same sum, and the
/// four column accumulations are independent SIMD operations (a matrix-vector product per
/// influence would chain its four multiply-adds). The influence order is fixed, so the result
/// does not depend on the thread that computes it.
inline Vec3f skinOne(const SkinnedModel& model, std::span<const Affine3f> modelFromMesh,
                     std::uint32_t v) {
  const std::uint32_t begin = model.skin.offsets[v];
  const std::uint32_t end = model.skin.offsets[v + 1];
  Eigen::Matrix4f blend =
      model.skin.weights[begin] * modelFromMesh[model.skin.joints[begin]].matrix();
  for (std::uint32_t k = begin + 1; k < end; ++k) {
    blend += model.skin.weights[k] * modelFromMesh[model.skin.joints[k]].matrix();
  }
  const Vec3f& x = model.bind_mesh.vertices[v];
  return (blend * Eigen::Vector4f(x.x(), x.y(), x.z(), 1.f)).head<3>();
}

}  // namespace

void SkinWeights::addVertex(std::span<const std::uint32_t> vertexJoints,
                            std::span<const float> vertexWeights) {
  if (offsets.empty()) offsets.push_back(0);
  const std::size_t n = std::min(vertexJoints.size(), vertexWeights.size());
  joints.insert(joints.end(), vertexJoints.begin(), vertexJoints.begin() + n);
  weights.insert(weights.end(), vertexWeights.begin(), vertexWeights.begin() + n);
  offsets.push_back(static_cast<std::uint32_t>(joints.size()));
}

void SkinWeights::addRigidVertex(std::uint32_t joint) {
  const float one = 1.f;
  addVertex(std::span<const std::uint32_t>(&joint, 1), std::span<const float>(&one, 1));
}

void SkinWeights::validate(std::size_t vertexCount, std::size_t jointCount,
                           const std::string& source) const {
  if (offsets.empty() || offsets.front() != 0 || offsets.back() != joints.size() ||
      joints.size() != weights.size()) {
    throw DataError(source + ": skin weight table is malformed (offsets/joints/weights sizes " +
                    std::to_string(offsets.size()) + "/" + std::to_string(joints.size()) + "/" +
                    std::to_string(weights.size()) + ")");
  }
  if (this->vertexCount() != vertexCount) {
    throw DataError(source + ": skin weights cover " + std::to_string(this->vertexCount()) +
                    " vertices, the mesh has " + std::to_string(vertexCount));
  }
  for (std::size_t v = 0; v < vertexCount; ++v) {
    const std::uint32_t begin = offsets[v], end = offsets[v + 1];
    if (end < begin)
      throw DataError(source + ": skin weight offsets decrease at vertex " + std::to_string(v));
    if (end == begin) {
      throw DataError(source + ": vertex " + std::to_string(v) + " has no skin weight (unbound)");
    }
    double sum = 0.0;
    for (std::uint32_t k = begin; k < end; ++k) {
      if (joints[k] >= jointCount) {
        throw DataError(source + ": vertex " + std::to_string(v) + " is bound to joint " +
                        std::to_string(joints[k]) + ", the skeleton has " +
                        std::to_string(jointCount));
      }
      if (!std::isfinite(weights[k]) || !(weights[k] > 0.f)) {
        throw DataError(source + ": vertex " + std::to_string(v) + " has weight " +
                        std::to_string(weights[k]) + " (must be finite and positive)");
      }
      sum += weights[k];
    }
    if (std::abs(sum - 1.0) > 1e-4) {
      throw DataError(source + ": weights of vertex " + std::to_string(v) + " sum to " +
                      std::to_string(sum) + ", not 1");
    }
  }
}

void normalizeSkinWeights(SkinWeights& skin, const std::string& source) {
  SkinWeights out;
  out.offsets.reserve(skin.offsets.size());
  out.joints.reserve(skin.joints.size());
  out.weights.reserve(skin.weights.size());
  for (std::size_t v = 0; v < skin.vertexCount(); ++v) {
    double sum = 0.0;
    for (std::uint32_t k = skin.offsets[v]; k < skin.offsets[v + 1]; ++k) {
      if (std::isfinite(skin.weights[k]) && skin.weights[k] > 0.f) sum += skin.weights[k];
    }
    if (!(sum > 0.0) || !std::isfinite(sum)) {
      throw DataError(source + ": vertex " + std::to_string(v) +
                      " has no positive skin weight, so it cannot be skinned");
    }
    for (std::uint32_t k = skin.offsets[v]; k < skin.offsets[v + 1]; ++k) {
      if (std::isfinite(skin.weights[k]) && skin.weights[k] > 0.f) {
        out.joints.push_back(skin.joints[k]);
        out.weights.push_back(static_cast<float>(skin.weights[k] / sum));
      }
    }
    out.offsets.push_back(static_cast<std::uint32_t>(out.joints.size()));
  }
  skin = std::move(out);
}

void SkinnedModel::validate() const {
  bind_mesh.validate(source);
  skeleton.validate(source);
  skin.validate(bind_mesh.vertexCount(), skeleton.size(), source);
  for (const AnimationClip& clip : clips) clip.validate(skeleton, source);
}

std::size_t selectClip(const SkinnedModel& model, const std::string& name, std::size_t index,
                       const std::string& path) {
  std::string list;
  for (std::size_t c = 0; c < model.clips.size(); ++c) {
    if (!list.empty()) list += ", ";
    list += std::to_string(c) + ": '" + model.clips[c].name + "'";
  }
  if (model.clips.empty()) {
    throw ConfigError(path + ": '" + model.source + "' has no animation clips");
  }
  if (name.empty()) {
    if (index < model.clips.size()) return index;
    throw ConfigError(path + ": clip index " + std::to_string(index) + " is out of range; '" +
                      model.source + "' has clips " + list);
  }
  for (std::size_t c = 0; c < model.clips.size(); ++c) {
    if (model.clips[c].name == name) return c;
  }
  throw ConfigError(path + ": no clip named '" + name + "' in '" + model.source +
                    "'; it has clips " + list);
}

void skinVertices(const SkinnedModel& model, std::span<const Affine3f> modelFromMesh,
                  std::span<Vec3f> outModel) {
  const std::size_t n = std::min(model.bind_mesh.vertexCount(), outModel.size());
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, 1024),
                    [&](const tbb::blocked_range<std::size_t>& range) {
                      for (std::size_t v = range.begin(); v != range.end(); ++v) {
                        outModel[v] = skinOne(model, modelFromMesh, static_cast<std::uint32_t>(v));
                      }
                    });
}

void skinVertexSubset(const SkinnedModel& model, std::span<const Affine3f> modelFromMesh,
                      std::span<const std::uint32_t> vertices, std::span<Vec3f> outModel) {
  const std::size_t n = std::min(vertices.size(), outModel.size());
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, 512),
                    [&](const tbb::blocked_range<std::size_t>& range) {
                      for (std::size_t i = range.begin(); i != range.end(); ++i) {
                        outModel[i] = skinOne(model, modelFromMesh, vertices[i]);
                      }
                    });
}

TriangleMesh poseMesh(const SkinnedModel& model, std::size_t clipIndex, double timeSeconds) {
  std::vector<JointPose> local;
  if (clipIndex == kBindPose) {
    local = bindLocalPose(model.skeleton);
  } else if (clipIndex < model.clips.size()) {
    local = sampleLocalPose(model.skeleton, model.clips[clipIndex], timeSeconds);
  } else {
    throw ConfigError("poseMesh: clip index " + std::to_string(clipIndex) + " is out of range; '" +
                      model.source + "' has " + std::to_string(model.clips.size()) + " clips");
  }
  const std::vector<Affine3f> skinning =
      skinningMatrices(model.skeleton, globalPose(model.skeleton, local));
  TriangleMesh mesh;
  mesh.triangles = model.bind_mesh.triangles;
  mesh.vertices.resize(model.bind_mesh.vertexCount());
  skinVertices(model, skinning, mesh.vertices);
  return mesh;
}

}  // namespace il::drivers
