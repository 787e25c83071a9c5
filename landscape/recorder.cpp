#include "il/landscape/recorder.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include "il/core/error.h"

namespace il::landscape {

std::size_t CaptureSettings::steps() const {
  return static_cast<std::size_t>(std::floor(duration_seconds / dt_seconds + 1e-9));
}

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

Recorder::Recorder(const SensorField& field, const CaptureSettings& capture)
    : field_(&field), capture_(capture) {
  capture_.validate();
}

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
  scratchSensor_.resize(n);
  field_->findAll(particles.positions, scratchSensor_);

  // Fixed-size chunks (independent of the thread count): count the particles inside and
  // find the first non-finite one per chunk, then write each chunk at its prefix offset.
  // The store's order is the driver's order whatever the number of threads.
  constexpr std::size_t kChunk = 16384;
  const std::size_t chunks = (n + kChunk - 1) / kChunk;
  std::vector<std::size_t> offset(chunks + 1, 0), firstBad(chunks, n);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, chunks), [&](const auto& r) {
    for (std::size_t c = r.begin(); c < r.end(); ++c) {
      std::size_t inside = 0;
      for (std::size_t i = c * kChunk; i < std::min(n, (c + 1) * kChunk); ++i) {
        if (!particles.positions[i].allFinite() || !particles.velocities[i].allFinite()) {
          firstBad[c] = i;
          break;
        }
        inside += scratchSensor_[i] >= 0;
      }
      offset[c + 1] = inside;
    }
  });
  for (std::size_t c = 0; c < chunks; ++c) {
    if (firstBad[c] < n) {
      std::ostringstream msg;
      msg << "recorder: particle " << particles.ids[firstBad[c]]
          << " has a non-finite position or velocity at t = " << timeSeconds << " s";
      throw RuntimeFailure(msg.str());
    }
    offset[c + 1] += offset[c];
  }
  const std::size_t inside = offset[chunks];
  if (samples_.size() + inside > capture_.max_samples) {
    std::ostringstream msg;
    msg << "recorder: capture would exceed capture.max_samples = " << capture_.max_samples
        << " at t = " << timeSeconds << " s; raise it or shorten the capture";
    throw RuntimeFailure(msg.str());
  }

  const auto frame = static_cast<std::uint32_t>(frameTimes_.size());
  frameTimes_.push_back(timeSeconds);
  const std::size_t base = samples_.size();
  if (samples_.capacity() < base + inside) {
    samples_.reserve(std::max(base + inside, 2 * samples_.capacity()));
  }
  samples_.resize(base + inside);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, chunks), [&](const auto& r) {
    for (std::size_t c = r.begin(); c < r.end(); ++c) {
      TrajectorySample* out = samples_.data() + base + offset[c];
      for (std::size_t i = c * kChunk; i < std::min(n, (c + 1) * kChunk); ++i) {
        const std::int32_t sensor = scratchSensor_[i];
        if (sensor < 0) continue;
        *out++ = {particles.positions[i], particles.velocities[i], frame, sensor, particles.ids[i]};
      }
    }
  });
}

std::size_t Recorder::memoryBytes() const {
  return samples_.capacity() * sizeof(TrajectorySample) + frameTimes_.capacity() * sizeof(double) +
         scratchSensor_.capacity() * sizeof(int);
}

std::size_t Recorder::distinctParticles() const {
  std::vector<ParticleId> ids(samples_.size());
  for (std::size_t i = 0; i < samples_.size(); ++i) ids[i] = samples_[i].particle;
  std::sort(ids.begin(), ids.end());
  return static_cast<std::size_t>(std::unique(ids.begin(), ids.end()) - ids.begin());
}

}  // namespace il::landscape
