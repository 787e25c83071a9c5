#pragma once
/// @file
/// @brief A rigid object moved along keyframed poses (linear translation, slerp rotation).

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "il/core/mesh.h"
#include "il/core/types.h"
#include "il/drivers/motion_driver.h"

namespace il::drivers {

/// @brief One pose of a rigid driver: `world = rotation * object + translation`.
struct RigidKeyframe {
  double time_seconds = 0.0;           ///< driver time of the pose (s)
  Vec3f translation = Vec3f::Zero();   ///< world position of the object origin (m)
  Quatf rotation = Quatf::Identity();  ///< need not be unit: normalised on use
};

/// @brief Settings of a RigidDriver (scene JSON keys are these field names).
struct RigidDriverSettings {
  /// Poses in strictly increasing time. One keyframe is a static object.
  std::vector<RigidKeyframe> keyframes;
  /// Motion particles sampled on the mesh surface (area-weighted).
  std::size_t particle_count = 2000;
  /// Seed of the surface sampling.
  std::uint64_t seed = 1;

  /// @brief Reports the first invalid field.
  /// @param path prefix of the names in the message, e.g. "scene.drivers[1]".
  /// @throw ConfigError naming the field, e.g. `driver.keyframes[2].time_seconds`, when
  ///        there is no keyframe, a time is not finite or not strictly after the previous
  ///        one, a translation is not finite, a rotation cannot be normalised (zero or
  ///        non-finite), or particle_count is 0.
  void validate(const std::string& path = "/driver") const;
};

/// @brief Moves a rigid mesh through keyframed poses and exposes surface points on it as
/// motion particles.
///
/// The pose at time t interpolates the two keyframes that bracket t: translation linearly,
/// rotation by slerp along the shortest arc (a segment turns by at most 180 degrees; key
/// more frames for larger turns). Before the first keyframe the object rests at the first
/// pose, after the last keyframe at the last pose. At a keyframe time the segment that
/// starts there applies, so velocities are right-sided.
///
/// Velocities are analytic, not differences of positions: inside a segment the pose is
/// `x(t) = R(t) x_obj + T(t)` with `R(t) = exp(s(t) θ â) R_k`, so
/// `v = (T_{k+1} - T_k) / Δt + ω × (R(t) x_obj)` with the constant world-frame angular
/// velocity `ω = θ â / Δt` of the segment. Outside the keyed range v = 0.
///
/// Particle i (id i, 0 <= i < particle_count) is a fixed point of the object, stored in the
/// object frame: the i-th pick of bilateral farthest point sampling (drivers/motion_sampling.h,
/// the paper's motion-particle sampling) seeded with `seed`, so particles spread evenly and
/// crowd where the surface has fine detail.
/// The state is computed in double precision and stored as floats.
class RigidDriver : public MotionDriver {
 public:
  /// @brief Samples the motion particles and poses the object at time 0.
  /// @param objectFrameMesh the object in its own frame (m); copied in.
  /// @param settings keyframes and sampling.
  /// @throw ConfigError from RigidDriverSettings::validate("driver").
  /// @throw DataError when the mesh is unusable (no triangles, no area, NaN).
  RigidDriver(TriangleMesh objectFrameMesh, RigidDriverSettings settings);

  ParticleView particles() const override;
  /// True once timeSeconds() >= the last keyframe time.
  bool finished() const override;
  std::string kind() const override { return "rigid"; }

  /// Pose of the object at the current time (object frame to world frame).
  Affine3f worldFromObject() const;
  /// World-frame angular velocity at the current time (rad/s); zero outside the keys.
  Vec3f angularVelocity() const { return angularVelocity_.cast<float>(); }
  /// Velocity of the object origin at the current time (m/s); zero outside the keys.
  Vec3f linearVelocity() const { return linearVelocity_.cast<float>(); }
  /// The mesh as given, in its own frame.
  const TriangleMesh& objectFrameMesh() const { return objectMesh_; }
  /// @brief The mesh posed at the current time (world frame).
  /// Computed on first use after an advance, so drivers whose mesh nobody asks for pay
  /// nothing; the reference is valid until the next advance.
  const TriangleMesh& meshAtCurrentTime() const;
  const TriangleMesh* surfaceAtCurrentTime() const override { return &meshAtCurrentTime(); }
  /// The motion particles in the object frame (index = id).
  const std::vector<Vec3f>& objectFramePoints() const { return objectPoints_; }
  const RigidDriverSettings& settings() const { return settings_; }

 protected:
  void onAdvance(double dtSeconds) override;

 private:
  /// Sets pose_, velocities and the particle arrays for time `t`.
  void updateState(double t);

  TriangleMesh objectMesh_;
  RigidDriverSettings settings_;
  std::vector<Eigen::Quaterniond> rotations_;  // unit rotations of the keyframes
  std::vector<Vec3d> segmentOmega_;            // angular velocity of segment k..k+1 (rad/s)

  std::vector<Vec3f> objectPoints_;
  std::vector<ParticleId> ids_;
  std::vector<Vec3f> positions_;
  std::vector<Vec3f> velocities_;

  Eigen::Quaterniond rotation_ = Eigen::Quaterniond::Identity();
  Vec3d translation_ = Vec3d::Zero();
  Vec3d angularVelocity_ = Vec3d::Zero();
  Vec3d linearVelocity_ = Vec3d::Zero();

  mutable TriangleMesh worldMesh_;
  mutable bool worldMeshStale_ = true;
};

}  // namespace il::drivers
