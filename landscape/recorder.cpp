#include "landscape/recorder.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_reduce.h>

#include "core/error.h"

namespace il::landscape {

void CaptureSettings::validate(const std::string& path) const {
  if (!std::isfinite(dt_seconds) || dt_seconds <= 0.0) {
    throw ConfigError(path + "/dt_seconds must be finite and > 0, got " +
                      std::to_string(dt_seconds));
  }
  if (!std::isfinite(duration_seconds) || duration_seconds < dt_seconds) {
    throw ConfigError(path + "/duration_seconds must be finite and >= dt_seconds, got " +
                      std::to_string(duration_seconds));
  }
  if (max_samples == 0) throw ConfigError(path + "/max_samples must be > 0");
}

Recorder::Recorder(const SensorField& field, std::size_t maxSamples)
    : field_(&field), maxSamples_(maxSamples) {}

void Recorder::record(double timeSeconds, const ParticleView& particles) {
  if (!particles.consistent()) {
    throw DataError("recorder: particle view arrays differ in length (ids " +
                    std::to_string(particles.ids.size()) + ", positions " +
                    std::to_string(particles.positions.size()) + ", velocities " +
                    std::to_string(particles.velocities.size()) + ")");
  }
  if (!frameTimes_.empty() && !(timeSeconds > frameTimes_.back())) {
    throw DataError("recorder: frame time " + std::to_string(timeSeconds) +
                    " s does not follow the previous frame at " +
                    std::to_string(frameTimes_.back()) + " s");
  }
  const std::size_t n = particles.size();

  // First non-finite particle (smallest index, so the message does not depend on threads).
  const std::size_t bad = tbb::parallel_reduce(
      tbb::blocked_range<std::size_t>(0, n), n,
      [&](const tbb::blocked_range<std::size_t>& r, std::size_t found) {
        for (std::size_t i = r.begin(); i < r.end() && i < found; ++i) {
          if (!particles.positions[i].allFinite() || !particles.velocities[i].allFinite()) {
            return i;
          }
        }
        return found;
      },
      [](std::size_t a, std::size_t b) { return std::min(a, b); });
  if (bad < n) {
    std::ostringstream msg;
    msg << "recorder: particle " << particles.ids[bad] << " has a non-finite position or "
        << "velocity at t = " << timeSeconds << " s";
    throw RuntimeFailure(msg.str());
  }

  scratchSensor_.resize(n);
  field_->findAll(particles.positions, scratchSensor_);

  std::size_t inside = 0;
  for (std::int32_t s : scratchSensor_) inside += s >= 0;
  if (samples_.size() + inside > maxSamples_) {
    std::ostringstream msg;
    msg << "recorder: capture would exceed capture.max_samples = " << maxSamples_
        << " at t = " << timeSeconds << " s; raise it or shorten the capture";
    throw RuntimeFailure(msg.str());
  }

  const auto frame = static_cast<std::uint32_t>(frameTimes_.size());
  frameTimes_.push_back(timeSeconds);
  // Sequential compaction keeps the driver's order, so the store is thread-count independent.
  for (std::size_t i = 0; i < n; ++i) {
    const std::int32_t s = scratchSensor_[i];
    if (s < 0) continue;
    samples_.push_back({particles.positions[i], particles.velocities[i], frame, s,
                        particles.ids[i]});
  }
}

std::size_t Recorder::memoryBytes() const {
  return samples_.capacity() * sizeof(TrajectorySample) +
         frameTimes_.capacity() * sizeof(double) + scratchSensor_.capacity() * sizeof(int);
}

std::size_t Recorder::distinctParticles() const {
  std::vector<ParticleId> ids(samples_.size());
  for (std::size_t i = 0; i < samples_.size(); ++i) ids[i] = samples_[i].particle;
  std::sort(ids.begin(), ids.end());
  return static_cast<std::size_t>(std::unique(ids.begin(), ids.end()) - ids.begin());
}

}  // namespace il::landscape
