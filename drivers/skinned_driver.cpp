#include "il/drivers/skinned_driver.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <unordered_map>
#include <utility>

#include "il/core/error.h"
#include "il/drivers/motion_sampling.h"

namespace il::drivers {

namespace {

std::string number(double x) {
  return std::to_string(x);
}

}  // namespace

void SkinnedDriverSettings::validate(const std::string& path) const {
  if (!std::isfinite(speed_factor) || !(speed_factor > 0.0)) {
    throw ConfigError(path + "/speed_factor must be finite and positive, got " +
                      number(speed_factor));
  }
  if (start_seconds && (!std::isfinite(*start_seconds) || *start_seconds < 0.0)) {
    throw ConfigError(path + "/start_seconds must be finite and >= 0, got " +
                      number(*start_seconds));
  }
  if (end_seconds && (!std::isfinite(*end_seconds) || *end_seconds < 0.0)) {
    throw ConfigError(path + "/end_seconds must be finite and >= 0, got " + number(*end_seconds));
  }
  if (start_seconds && end_seconds && !(*end_seconds > *start_seconds)) {
    throw ConfigError(path + "/end_seconds must be greater than start_seconds " +
                      number(*start_seconds) + ", got " + number(*end_seconds));
  }
  if (!world_from_model.matrix().allFinite() ||
      !(std::abs(world_from_model.linear().determinant()) > 0.f)) {
    throw ConfigError(path + "/world_from_model must be finite and invertible");
  }
  if (particle_count == 0) {
    throw ConfigError(path + "/particle_count must be positive, got 0");
  }
}

SkinnedMeshDriver::SkinnedMeshDriver(SkinnedModel model, SkinnedDriverSettings settings,
                                     const std::string& path)
    : model_(std::move(model)), settings_(std::move(settings)) {
  settings_.validate(path);
  model_.validate();
  clipIndex_ = selectClip(model_, settings_.clip, settings_.clip_index, path + "/clip");
  const AnimationClip& clip = model_.clips[clipIndex_];
  start_ = settings_.start_seconds.value_or(0.0);
  end_ = settings_.end_seconds.value_or(clip.duration_seconds);
  // A range outside the clip would only replay a clamped end pose: say so instead.
  const double tolerance = 1e-9 * std::max(1.0, clip.duration_seconds);
  if (start_ > clip.duration_seconds + tolerance) {
    throw ConfigError(path + "/start_seconds " + number(start_) + " is after the end of clip '" +
                      clip.name + "' (" + number(clip.duration_seconds) + " s)");
  }
  if (end_ > clip.duration_seconds + tolerance) {
    throw ConfigError(path + "/end_seconds " + number(end_) + " is after the end of clip '" +
                      clip.name + "' (" + number(clip.duration_seconds) + " s)");
  }
  if (end_ < start_) {
    throw ConfigError(path + "/start_seconds " + number(start_) + " is after the range end " +
                      number(end_));
  }
  if (settings_.loop && !(end_ > start_)) {
    throw ConfigError(path + "/loop needs a range of non-zero length; clip '" + clip.name +
                      "' plays [" + number(start_) + ", " + number(end_) + "] s");
  }

  MotionSamplingSettings sampling;
  sampling.particle_count = settings_.particle_count;
  sampling.bilateral = settings_.bilateral;
  sampling.seed = settings_.seed;
  bindings_ = sampleMotionParticles(model_.bind_mesh, sampling);

  // Skin only the corners the particles use: at most 3 per particle, shared where particles
  // sit on the same or neighbouring triangles.
  std::unordered_map<std::uint32_t, std::uint32_t> slotOf;
  cornerSlots_.resize(bindings_.size());
  for (std::size_t i = 0; i < bindings_.size(); ++i) {
    const auto& tri = model_.bind_mesh.triangles[bindings_[i].triangle];
    for (int k = 0; k < 3; ++k) {
      const auto [it, inserted] =
          slotOf.try_emplace(tri[k], static_cast<std::uint32_t>(corners_.size()));
      if (inserted) corners_.push_back(tri[k]);
      cornerSlots_[i][k] = it->second;
    }
  }
  atA_.resize(corners_.size());
  before_.resize(corners_.size());
  after_.resize(corners_.size());

  const std::size_t n = bindings_.size();
  ids_.resize(n);
  positions_.resize(n);
  velocities_.resize(n);
  for (std::size_t i = 0; i < n; ++i) ids_[i] = static_cast<ParticleId>(i);
  updateState(0.0);
}

ParticleView SkinnedMeshDriver::particles() const {
  return {ids_, positions_, velocities_};
}

bool SkinnedMeshDriver::finished() const {
  return !settings_.loop && settings_.speed_factor * timeSeconds() >= end_ - start_;
}

double SkinnedMeshDriver::animationTimeAt(double driverSeconds) const {
  const double length = end_ - start_;
  double local = settings_.speed_factor * driverSeconds;
  if (settings_.loop) {
    local = std::fmod(local, length);
  } else {
    local = std::min(local, length);
  }
  return start_ + local;
}

void SkinnedMeshDriver::skinCorners(double a, std::vector<Vec3f>& out) const {
  const Skeleton& skeleton = model_.skeleton;
  const std::vector<JointPose> local = sampleLocalPose(skeleton, model_.clips[clipIndex_], a);
  const std::vector<Affine3f> skinning = skinningMatrices(skeleton, globalPose(skeleton, local));
  skinVertexSubset(model_, skinning, corners_, out);
}

void SkinnedMeshDriver::onAdvance(double dtSeconds) {
  updateState(timeSeconds() + dtSeconds);
}

void SkinnedMeshDriver::updateState(double driverSeconds) {
  animationTime_ = animationTimeAt(driverSeconds);
  worldMeshStale_ = true;
  skinCorners(animationTime_, atA_);

  // At rest past the end of a non-looping range; else the central difference, one-sided
  // where a +- delta leaves the range (the motion is not defined beyond it).
  const bool resting = !settings_.loop && settings_.speed_factor * driverSeconds >= end_ - start_;
  const double a0 = std::max(start_, animationTime_ - kVelocityDeltaSeconds);
  const double a1 = std::min(end_, animationTime_ + kVelocityDeltaSeconds);
  const bool moving = !resting && a1 > a0;
  if (moving) {
    skinCorners(a0, before_);
    skinCorners(a1, after_);
  }
  const float velocityScale = moving ? static_cast<float>(settings_.speed_factor / (a1 - a0)) : 0.f;

  const Affine3f& worldFromModel = settings_.world_from_model;
  const Mat3f linear = worldFromModel.linear();
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, bindings_.size(), 256),
                    [&](const tbb::blocked_range<std::size_t>& range) {
                      for (std::size_t i = range.begin(); i != range.end(); ++i) {
                        const SurfaceSample& s = bindings_[i];
                        const auto& slot = cornerSlots_[i];
                        const Vec3f x =
                            s.wa * atA_[slot[0]] + s.wb * atA_[slot[1]] + s.wc * atA_[slot[2]];
                        positions_[i] = worldFromModel * x;
                        if (!moving) {
                          velocities_[i] = Vec3f::Zero();
                          continue;
                        }
                        // Differences per corner first: the positions cancel before the
                        // barycentric blend, which keeps the rounding small.
                        const Vec3f dx = s.wa * (after_[slot[0]] - before_[slot[0]]) +
                                         s.wb * (after_[slot[1]] - before_[slot[1]]) +
                                         s.wc * (after_[slot[2]] - before_[slot[2]]);
                        velocities_[i] = velocityScale * (linear * dx);
                      }
                    });
}

const TriangleMesh& SkinnedMeshDriver::meshAtCurrentTime() const {
  if (worldMeshStale_) {
    worldMesh_ = poseMesh(model_, clipIndex_, animationTime_);
    worldMesh_.transform(settings_.world_from_model);
    worldMeshStale_ = false;
  }
  return worldMesh_;
}

}  // namespace il::drivers
