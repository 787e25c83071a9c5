#pragma once
/// @file
/// @brief A skinned, animated character as a motion driver (the paper's humans and hands).

#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "il/core/mesh.h"
#include "il/core/surface_sampling.h"
#include "il/core/types.h"
#include "il/drivers/motion_driver.h"
#include "il/drivers/skinned_mesh.h"

namespace il::drivers {

/// @brief Settings of a SkinnedMeshDriver (scene JSON keys are these field names).
struct SkinnedDriverSettings {
  /// Clip to play, by name; empty: by `clip_index`.
  std::string clip;
  /// Clip to play when `clip` is empty (0 = the first clip of the file).
  std::size_t clip_index = 0;
  /// Animation time = start + speed_factor * driver time (1x, 2x, 4x in the paper's speed
  /// experiments). Must be finite and positive.
  double speed_factor = 1.0;
  /// Animation time where the driver starts (s); unset: 0.
  std::optional<double> start_seconds;
  /// Animation time where the driver ends (s); unset: the clip's duration.
  std::optional<double> end_seconds;
  /// Placement of the character: world frame from model frame (m). A unit scale of the
  /// file (centimetres, inches) goes here too.
  Affine3f world_from_model = Affine3f::Identity();
  /// Motion particles bound to the skin (bilateral farthest point sampling of the bind mesh).
  std::size_t particle_count = 2000;
  /// Bilateral (feature-size weighted) sampling, as in the paper; false: plain Euclidean.
  bool bilateral = true;
  /// Seed of the motion-particle sampling.
  std::uint64_t seed = 1;
  /// Play the range again and again; finished() then never turns true.
  bool loop = false;

  /// @brief Reports the first invalid field.
  /// @param path JSON path of this object, e.g. "/drivers/0".
  /// @throw ConfigError naming `path/field` and the value when speed_factor is not finite and
  ///        positive, a range bound is negative or not finite, end <= start, the placement is
  ///        not finite or not invertible, or particle_count is 0.
  void validate(const std::string& path = "/driver") const;
};

/// @brief Plays a clip of a SkinnedModel and exposes points on its skin as motion particles.
///
/// - **Time.** Driver time t maps to animation time `a = start + speed_factor * t`, within the
///   clip range [start, end]. Past the end the character rests at the end pose (velocity 0)
///   and finished() is true; with `loop` the range repeats (a wraps to start).
/// - **Particles.** Particle i (id i) is a fixed point of the skin: triangle + barycentric
///   weights chosen on the bind mesh by sampleMotionParticles() (bilateral farthest point
///   sampling). Its position is the barycentric blend of the three skinned corners, placed
///   by world_from_model.
/// - **Velocities** are derivatives of the skinned positions of the same bound points, not
///   differences of capture frames: a central difference over animation times a +- delta with
///   delta = 1 ms (kVelocityDeltaSeconds), each side clamped to the range (one-sided at its
///   ends), times speed_factor to convert to driver time: v = speed * dx/da.
class SkinnedMeshDriver : public MotionDriver {
 public:
  /// Half-width of the central difference of velocities, in animation time (s).
  static constexpr double kVelocityDeltaSeconds = 1e-3;

  /// @brief Selects the clip, samples the motion particles and poses the character at t = 0.
  /// @param model the character (validated here); moved in.
  /// @param settings see SkinnedDriverSettings.
  /// @param path JSON path for messages, e.g. "/drivers/0".
  /// @throw ConfigError from settings.validate(path), an unknown clip (selectClip), or a
  ///        range beyond the clip's duration.
  /// @throw DataError when the model is invalid or has too few points for the particles.
  SkinnedMeshDriver(SkinnedModel model, SkinnedDriverSettings settings,
                    const std::string& path = "/driver");

  ParticleView particles() const override;
  /// True once the animation time reached the end of the range (never with `loop`).
  bool finished() const override;
  std::string kind() const override { return "skinned"; }

  /// Animation time of the current state (s).
  double animationTimeSeconds() const { return animationTime_; }
  /// Index of the clip being played in model().clips.
  std::size_t clipIndex() const { return clipIndex_; }
  /// Start and end of the played range (animation time, s).
  double rangeStartSeconds() const { return start_; }
  double rangeEndSeconds() const { return end_; }
  const SkinnedModel& model() const { return model_; }
  const SkinnedDriverSettings& settings() const { return settings_; }
  /// The motion particles' binding to the bind mesh (index = id).
  const std::vector<SurfaceSample>& particleBindings() const { return bindings_; }
  /// @brief The whole skinned mesh at the current time, world frame. Computed on first use
  /// after an advance; the reference is valid until the next advance.
  const TriangleMesh& meshAtCurrentTime() const;
  const TriangleMesh* surfaceAtCurrentTime() const override { return &meshAtCurrentTime(); }

 protected:
  void onAdvance(double dtSeconds) override;

 private:
  /// Animation time for driver time t (wrapping or clamping to the range).
  double animationTimeAt(double driverSeconds) const;
  /// Skinned (model frame) positions of the used corners at animation time a.
  void skinCorners(double a, std::vector<Vec3f>& out) const;
  /// Sets positions and velocities for driver time t.
  void updateState(double driverSeconds);

  SkinnedModel model_;
  SkinnedDriverSettings settings_;
  std::size_t clipIndex_ = 0;
  double start_ = 0.0, end_ = 0.0;
  double animationTime_ = 0.0;

  std::vector<SurfaceSample> bindings_;
  std::vector<std::uint32_t> corners_;  // unique bind-mesh vertices used by the particles
  // per particle: positions of its corners a, b, c in corners_
  std::vector<std::array<std::uint32_t, 3>> cornerSlots_;
  std::vector<Vec3f> atA_, before_, after_;  // skinned corners (scratch)

  std::vector<ParticleId> ids_;
  std::vector<Vec3f> positions_;
  std::vector<Vec3f> velocities_;

  mutable TriangleMesh worldMesh_;
  mutable bool worldMeshStale_ = true;
};

}  // namespace il::drivers
