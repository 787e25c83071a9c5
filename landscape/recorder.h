#pragma once
/// @file
/// @brief Particle tracking: bins each capture step's motion particles into sensors.

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "il/core/particle_view.h"
#include "il/landscape/sensor_field.h"

namespace il::landscape {

/// One motion particle seen inside a sensor at one capture frame (40 bytes).
struct TrajectorySample {
  Vec3f position;       ///< world units
  Vec3f velocity;       ///< world units per second
  std::uint32_t frame;  ///< capture frame index; time = Recorder::frameTimes()[frame]
  std::int32_t sensor;  ///< index into SensorField::sensors()
  ParticleId particle;  ///< driver-given stable id
};

/// Capture parameters (scene key `capture`).
struct CaptureSettings {
  double dt_seconds = 0.025;      ///< capture step, the paper's Δt
  double duration_seconds = 4.0;  ///< capture stops here, or earlier when the driver ends
  /// Upper bound on stored samples. At 40 bytes a sample the default caps memory at 1 GB
  /// (the paper captured 0.1–8 M samples). Exceeding it stops the capture with an error
  /// that says so, never a silent drop.
  std::size_t max_samples = 25'000'000;
  /// A capture that records no sample (no motion particle ever entered the interaction
  /// space) is an error unless this is set: an all-zero signature is rarely what was meant.
  bool allow_empty = false;

  /// Capture steps after t = 0: frame k is at k dt for k = 0 .. steps(), unless the driver
  /// ends first.
  std::size_t steps() const;

  /// @throw ConfigError naming `<path>.<field>` and the value.
  void validate(const std::string& path = "/capture") const;
};

/// @brief Collects trajectory samples, frame by frame, in the order they are recorded.
///
/// Storage is append-only and ordered by (frame, position in the driver's view), which makes
/// the result independent of the number of threads. Per sensor, samples therefore appear in
/// time order, which the encoder uses to cut time-span prefixes.
class Recorder {
 public:
  /// @brief A recorder for frames captured every `capture.dt_seconds`, holding at most
  /// `capture.max_samples` samples. The field must outlive the recorder.
  /// @throw ConfigError when the capture settings are invalid.
  Recorder(const SensorField& field, const CaptureSettings& capture);

  /// @brief Records one capture frame at `timeSeconds` (strictly after the previous one).
  ///
  /// Particles outside the interaction space are skipped. TBB-parallel lookup.
  /// @throw DataError when the view's arrays differ in length.
  /// @throw RuntimeFailure naming the particle and time on a non-finite position or
  ///        velocity, and when the max_samples bound would be exceeded.
  void record(double timeSeconds, const ParticleView& particles);

  const std::vector<TrajectorySample>& samples() const { return samples_; }
  const std::vector<double>& frameTimes() const { return frameTimes_; }
  const SensorField& field() const { return *field_; }
  /// The capture settings given at construction (their dt is recorded in signatures).
  const CaptureSettings& capture() const { return capture_; }
  /// Bytes held by the sample store (capacity, not size).
  std::size_t memoryBytes() const;
  /// Number of distinct particle ids seen inside the space so far.
  std::size_t distinctParticles() const;

 private:
  const SensorField* field_;
  CaptureSettings capture_;
  std::vector<TrajectorySample> samples_;
  std::vector<double> frameTimes_;
  std::vector<std::int32_t> scratchSensor_;  // reused per frame
};

}  // namespace il::landscape
