#pragma once
/// @file
/// @brief Emitters, sinks and a wind tunnel run together after every solver step.

#include <cstdint>
#include <memory>
#include <vector>

#include "il/sph/emitter.h"
#include "il/sph/sink.h"
#include "il/sph/wind_tunnel.h"

namespace il::sph {

class Solver;

/// @brief Owns the particle sources and sinks of one solver and keeps the books:
/// initial + emitted - deleted = live, after every apply().
///
/// Order inside apply(): sinks and lifetimes delete, the wind tunnel drives its buffer and
/// emits inlet layers, then the emitters emit (their particles get their death times).
/// Not copyable or movable: attach() registers a callback that points at this object.
class FlowControl {
 public:
  FlowControl() = default;
  FlowControl(const FlowControl&) = delete;
  FlowControl& operator=(const FlowControl&) = delete;

  void addEmitter(std::unique_ptr<Emitter> emitter);
  void setSinks(ParticleSinks sinks) { sinks_ = std::move(sinks); }
  /// Takes the tunnel and narrows the kill box to its domain.
  void setWindTunnel(std::unique_ptr<WindTunnel> tunnel);

  /// @brief Registers apply() as a step callback of `solver`, which must outlive nothing
  /// more than this object; records the current particle count as the initial one.
  void attach(Solver& solver);
  /// @brief Deletes and emits what is due at the solver's current time.
  void apply(Solver& solver);

  std::uint64_t initialCount() const { return initial_; }
  std::uint64_t emittedCount() const { return emitted_; }
  const DeletionCounts& deleted() const { return sinks_.deleted(); }
  /// initial + emitted - deleted (equals the solver's particle count when the books hold).
  std::uint64_t expectedLiveCount() const { return initial_ + emitted_ - deleted().total(); }

  /// Ids emitted since the last call (the driver picks fresh tracked particles from them).
  std::vector<ParticleId> takeBorn();

  const std::vector<std::unique_ptr<Emitter>>& emitters() const { return emitters_; }
  const WindTunnel* windTunnel() const { return tunnel_.get(); }
  ParticleSinks& sinks() { return sinks_; }

 private:
  std::vector<std::unique_ptr<Emitter>> emitters_;
  std::unique_ptr<WindTunnel> tunnel_;
  ParticleSinks sinks_;
  std::vector<ParticleId> born_, scratch_;
  std::uint64_t initial_ = 0, emitted_ = 0;
};

}  // namespace il::sph
