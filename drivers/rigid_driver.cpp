#include "il/drivers/rigid_driver.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <utility>

#include "il/core/error.h"
#include "il/core/surface_sampling.h"
#include "il/drivers/motion_sampling.h"

namespace il::drivers {

namespace {

std::string keyName(const std::string& path, std::size_t k, const char* field) {
  return path + "/keyframes/" + std::to_string(k) + "/" + field;
}

Eigen::Quaterniond unitRotation(const Quatf& q) {
  return q.cast<double>().normalized();
}

}  // namespace

void RigidDriverSettings::validate(const std::string& path) const {
  if (keyframes.empty()) {
    throw ConfigError(path + "/keyframes needs at least one keyframe");
  }
  for (std::size_t k = 0; k < keyframes.size(); ++k) {
    const RigidKeyframe& key = keyframes[k];
    if (!std::isfinite(key.time_seconds)) {
      throw ConfigError(keyName(path, k, "time_seconds") + ": must be finite, got " +
                        std::to_string(key.time_seconds));
    }
    if (k > 0 && !(key.time_seconds > keyframes[k - 1].time_seconds)) {
      throw ConfigError(keyName(path, k, "time_seconds") + ": must be greater than the previous " +
                        "keyframe's " + std::to_string(keyframes[k - 1].time_seconds) + ", got " +
                        std::to_string(key.time_seconds));
    }
    if (!key.translation.allFinite()) {
      throw ConfigError(keyName(path, k, "translation") + ": must be finite");
    }
    const double norm = key.rotation.cast<double>().norm();
    if (!key.rotation.coeffs().allFinite() || !(norm > 0.0) || !std::isfinite(norm)) {
      throw ConfigError(keyName(path, k, "rotation") +
                        ": quaternion must be finite and non-zero to normalise, got norm " +
                        std::to_string(norm));
    }
  }
  if (particle_count == 0) {
    throw ConfigError(path + "/particle_count must be positive, got 0");
  }
}

RigidDriver::RigidDriver(TriangleMesh objectFrameMesh, RigidDriverSettings settings)
    : objectMesh_(std::move(objectFrameMesh)), settings_(std::move(settings)) {
  settings_.validate("driver");
  objectMesh_.validate("rigid driver mesh");

  const auto& keys = settings_.keyframes;
  rotations_.reserve(keys.size());
  for (const RigidKeyframe& key : keys) rotations_.push_back(unitRotation(key.rotation));
  for (std::size_t k = 0; k + 1 < keys.size(); ++k) {
    // Relative rotation in the world frame, R_{k+1} = dq R_k; flipping the sign of dq picks
    // the shorter of the two arcs, the one slerp follows.
    Eigen::Quaterniond dq = rotations_[k + 1] * rotations_[k].conjugate();
    if (dq.w() < 0.0) dq.coeffs() = -dq.coeffs();
    const Eigen::AngleAxisd aa(dq);
    const double dt = keys[k + 1].time_seconds - keys[k].time_seconds;
    segmentOmega_.push_back(aa.axis() * (aa.angle() / dt));
  }

  MotionSamplingSettings sampling;
  sampling.particle_count = settings_.particle_count;
  sampling.seed = settings_.seed;
  const std::vector<SurfaceSample> samples = sampleMotionParticles(objectMesh_, sampling);
  const std::size_t n = samples.size();
  objectPoints_.resize(n);
  ids_.resize(n);
  positions_.resize(n);
  velocities_.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    objectPoints_[i] = samples[i].position(objectMesh_);
    ids_[i] = static_cast<ParticleId>(i);
  }
  updateState(0.0);
}

ParticleView RigidDriver::particles() const {
  return {ids_, positions_, velocities_};
}

bool RigidDriver::finished() const {
  return timeSeconds() >= settings_.keyframes.back().time_seconds;
}

Affine3f RigidDriver::worldFromObject() const {
  Affine3f pose = Affine3f::Identity();
  pose.translate(translation_.cast<float>());
  pose.rotate(rotation_.cast<float>());
  return pose;
}

const TriangleMesh& RigidDriver::meshAtCurrentTime() const {
  if (worldMeshStale_) {
    worldMesh_ = objectMesh_;
    worldMesh_.transform(worldFromObject());
    worldMeshStale_ = false;
  }
  return worldMesh_;
}

void RigidDriver::onAdvance(double dtSeconds) {
  updateState(timeSeconds() + dtSeconds);
}

void RigidDriver::updateState(double t) {
  const auto& keys = settings_.keyframes;
  const auto after = std::upper_bound(
      keys.begin(), keys.end(), t,
      [](double time, const RigidKeyframe& key) { return time < key.time_seconds; });
  const std::size_t next = static_cast<std::size_t>(after - keys.begin());

  if (next == 0 || next == keys.size()) {
    // Outside the keyed range the object rests at the first or the last pose.
    const std::size_t k = next == 0 ? 0 : keys.size() - 1;
    rotation_ = rotations_[k];
    translation_ = keys[k].translation.cast<double>();
    angularVelocity_.setZero();
    linearVelocity_.setZero();
  } else {
    const std::size_t k = next - 1;
    const double t0 = keys[k].time_seconds;
    const double dt = keys[k + 1].time_seconds - t0;
    const double s = (t - t0) / dt;
    const Vec3d T0 = keys[k].translation.cast<double>();
    const Vec3d T1 = keys[k + 1].translation.cast<double>();
    const Vec3d& omega = segmentOmega_[k];
    const double speed = omega.norm();
    // Rotating R_k by the segment's angular velocity for (t - t0) is slerp written so that
    // dR/dt = [omega]x R holds exactly: position and velocity agree by construction.
    const Eigen::Quaterniond turn =
        speed > 0.0 ? Eigen::Quaterniond(Eigen::AngleAxisd(speed * (t - t0), omega / speed))
                    : Eigen::Quaterniond::Identity();
    rotation_ = (turn * rotations_[k]).normalized();
    translation_ = T0 + s * (T1 - T0);
    angularVelocity_ = omega;
    linearVelocity_ = (T1 - T0) / dt;
  }
  worldMeshStale_ = true;

  const Eigen::Matrix3d R = rotation_.toRotationMatrix();
  const Vec3d T = translation_;
  const Vec3d w = angularVelocity_;
  const Vec3d vT = linearVelocity_;
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, objectPoints_.size()),
                    [&](const tbb::blocked_range<std::size_t>& range) {
                      for (std::size_t i = range.begin(); i != range.end(); ++i) {
                        const Vec3d r = R * objectPoints_[i].cast<double>();
                        positions_[i] = (r + T).cast<float>();
                        velocities_[i] = (vT + w.cross(r)).cast<float>();
                      }
                    });
}

}  // namespace il::drivers
