#include "il/drivers/skeleton.h"

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "il/core/error.h"

namespace il::drivers {

namespace {

using Affine3d = Eigen::Affine3d;

Affine3d toDouble(const JointPose& pose) {
  Affine3d m = Affine3d::Identity();
  m.translate(pose.translation.cast<double>());
  m.rotate(pose.rotation.cast<double>().normalized());
  m.scale(pose.scale.cast<double>());
  return m;
}

std::string jointLabel(const Skeleton& skeleton, std::size_t j) {
  return "joint " + std::to_string(j) + " '" + skeleton.joints[j].name + "'";
}

template <class Key>
void checkKeyTimes(const std::vector<Key>& keys, const std::string& what) {
  for (std::size_t k = 0; k < keys.size(); ++k) {
    if (!std::isfinite(keys[k].time_seconds)) {
      throw DataError(what + " key " + std::to_string(k) + ": time is not finite");
    }
    if (k > 0 && !(keys[k].time_seconds > keys[k - 1].time_seconds)) {
      throw DataError(what + " key " + std::to_string(k) + ": time " +
                      std::to_string(keys[k].time_seconds) + " s is not after the previous " +
                      std::to_string(keys[k - 1].time_seconds) + " s");
    }
  }
}

/// Index k of the last key with time <= t, and the blend factor towards key k+1; clamps
/// outside the keyed range. Keys are few per joint (tens to thousands), binary search keeps
/// long mocap clips cheap.
template <class Key>
std::pair<std::size_t, float> bracket(const std::vector<Key>& keys, double t) {
  if (keys.size() == 1 || t <= keys.front().time_seconds) return {0, 0.f};
  if (t >= keys.back().time_seconds) return {keys.size() - 1, 0.f};
  const auto after = std::upper_bound(keys.begin(), keys.end(), t, [](double time, const Key& key) {
    return time < key.time_seconds;
  });
  const std::size_t k = static_cast<std::size_t>(after - keys.begin()) - 1;
  const double t0 = keys[k].time_seconds;
  const double t1 = keys[k + 1].time_seconds;
  return {k, static_cast<float>((t - t0) / (t1 - t0))};
}

Vec3f sampleVector(const std::vector<VectorKey>& keys, double t) {
  const auto [k, s] = bracket(keys, t);
  if (s == 0.f) return keys[k].value;
  return keys[k].value + s * (keys[k + 1].value - keys[k].value);
}

Quatf sampleRotation(const std::vector<RotationKey>& keys, double t) {
  const auto [k, s] = bracket(keys, t);
  // Equal keys (a joint held still) give that key exactly; slerp's weighted sum would wobble
  // by an ulp with s and show up as a spurious velocity.
  if (s == 0.f || keys[k].value.coeffs() == keys[k + 1].value.coeffs()) {
    return keys[k].value.normalized();
  }
  // Eigen's slerp already takes the shorter arc (it flips the sign for a negative dot).
  return keys[k].value.normalized().slerp(s, keys[k + 1].value.normalized()).normalized();
}

}  // namespace

Affine3f JointPose::parentFromJoint() const {
  return toDouble(*this).cast<float>();
}

int Skeleton::find(const std::string& name) const {
  for (std::size_t j = 0; j < joints.size(); ++j) {
    if (joints[j].name == name) return static_cast<int>(j);
  }
  return -1;
}

void Skeleton::validate(const std::string& source) const {
  if (joints.empty()) throw DataError(source + ": skeleton has no joints");
  for (std::size_t j = 0; j < joints.size(); ++j) {
    const Joint& joint = joints[j];
    if (joint.parent < -1 || joint.parent >= static_cast<int>(j)) {
      throw DataError(source + ": " + jointLabel(*this, j) + " has parent " +
                      std::to_string(joint.parent) +
                      "; parents must be stored before their children (-1 for a root)");
    }
    const JointPose& b = joint.bind_local;
    if (!b.translation.allFinite() || !b.rotation.coeffs().allFinite() || !b.scale.allFinite() ||
        !joint.joint_from_mesh.matrix().allFinite()) {
      throw DataError(source + ": " + jointLabel(*this, j) + " has a non-finite bind transform");
    }
    const float norm = b.rotation.norm();
    if (std::abs(norm - 1.f) > 1e-3f) {
      throw DataError(source + ": " + jointLabel(*this, j) +
                      " bind rotation is not a unit quaternion (|q| = " + std::to_string(norm) +
                      ")");
    }
    if ((b.scale.array() == 0.f).any()) {
      throw DataError(source + ": " + jointLabel(*this, j) + " has a zero bind scale");
    }
  }
}

void AnimationClip::validate(const Skeleton& skeleton, const std::string& source) const {
  const std::string where = source + ": clip '" + name + "'";
  if (!std::isfinite(duration_seconds) || duration_seconds < 0.0) {
    throw DataError(where + " has an invalid duration " + std::to_string(duration_seconds) + " s");
  }
  std::vector<char> seen(skeleton.size(), 0);
  for (std::size_t c = 0; c < channels.size(); ++c) {
    const JointChannel& ch = channels[c];
    if (ch.joint < 0 || ch.joint >= static_cast<int>(skeleton.size())) {
      throw DataError(where + " channel " + std::to_string(c) + " names joint " +
                      std::to_string(ch.joint) + ", the skeleton has " +
                      std::to_string(skeleton.size()));
    }
    if (seen[ch.joint]) {
      throw DataError(where + " has two channels for " + jointLabel(skeleton, ch.joint));
    }
    seen[ch.joint] = 1;
    const std::string label = where + " " + jointLabel(skeleton, ch.joint);
    checkKeyTimes(ch.translation_keys, label + " translation");
    checkKeyTimes(ch.rotation_keys, label + " rotation");
    checkKeyTimes(ch.scale_keys, label + " scale");
    for (const VectorKey& k : ch.translation_keys) {
      if (!k.value.allFinite()) throw DataError(label + " has a non-finite translation key");
    }
    for (const VectorKey& k : ch.scale_keys) {
      if (!k.value.allFinite()) throw DataError(label + " has a non-finite scale key");
    }
    for (const RotationKey& k : ch.rotation_keys) {
      const float n = k.value.norm();
      if (!k.value.coeffs().allFinite() || !(n > 1e-6f)) {
        throw DataError(label + " has a non-finite or zero rotation key");
      }
    }
  }
}

std::vector<JointPose> bindLocalPose(const Skeleton& skeleton) {
  std::vector<JointPose> pose(skeleton.size());
  for (std::size_t j = 0; j < skeleton.size(); ++j) pose[j] = skeleton.joints[j].bind_local;
  return pose;
}

void sampleLocalPose(const Skeleton& skeleton, const AnimationClip& clip, double timeSeconds,
                     std::span<JointPose> out) {
  for (std::size_t j = 0; j < skeleton.size() && j < out.size(); ++j) {
    out[j] = skeleton.joints[j].bind_local;
  }
  for (const JointChannel& ch : clip.channels) {
    if (ch.joint < 0 || static_cast<std::size_t>(ch.joint) >= out.size()) continue;
    JointPose& pose = out[static_cast<std::size_t>(ch.joint)];
    if (!ch.translation_keys.empty())
      pose.translation = sampleVector(ch.translation_keys, timeSeconds);
    if (!ch.rotation_keys.empty()) pose.rotation = sampleRotation(ch.rotation_keys, timeSeconds);
    if (!ch.scale_keys.empty()) pose.scale = sampleVector(ch.scale_keys, timeSeconds);
  }
}

std::vector<JointPose> sampleLocalPose(const Skeleton& skeleton, const AnimationClip& clip,
                                       double timeSeconds) {
  std::vector<JointPose> pose(skeleton.size());
  sampleLocalPose(skeleton, clip, timeSeconds, pose);
  return pose;
}

std::vector<Affine3f> globalPose(const Skeleton& skeleton, std::span<const JointPose> local) {
  const std::size_t n = std::min(skeleton.size(), local.size());
  std::vector<Affine3d> global(n);
  std::vector<Affine3f> out(n);
  for (std::size_t j = 0; j < n; ++j) {
    const int p = skeleton.joints[j].parent;
    global[j] =
        p < 0 ? toDouble(local[j]) : global[static_cast<std::size_t>(p)] * toDouble(local[j]);
    out[j] = global[j].cast<float>();
  }
  return out;
}

std::vector<Affine3f> skinningMatrices(const Skeleton& skeleton,
                                       std::span<const Affine3f> modelFromJoint) {
  const std::size_t n = std::min(skeleton.size(), modelFromJoint.size());
  std::vector<Affine3f> out(n);
  for (std::size_t j = 0; j < n; ++j) {
    out[j] = (modelFromJoint[j].cast<double>() * skeleton.joints[j].joint_from_mesh.cast<double>())
                 .cast<float>();
  }
  return out;
}

void setInverseBindFromBindPose(Skeleton& skeleton) {
  const std::vector<JointPose> bind = bindLocalPose(skeleton);
  // Recompose in double and invert there, so that skinning at the bind pose gives the
  // identity to float rounding.
  std::vector<Affine3d> global(skeleton.size());
  for (std::size_t j = 0; j < skeleton.size(); ++j) {
    const int p = skeleton.joints[j].parent;
    global[j] = p < 0 ? toDouble(bind[j]) : global[static_cast<std::size_t>(p)] * toDouble(bind[j]);
    skeleton.joints[j].joint_from_mesh = global[j].inverse(Eigen::Affine).cast<float>();
  }
}

}  // namespace il::drivers
