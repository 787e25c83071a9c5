#pragma once
/// @file
/// @brief The one interface everything that moves implements.
///
/// ## Contract (what an implementation promises)
/// - **Time.** A driver starts at time 0 s. `advance(dt)` moves it forward by exactly `dt`
///   seconds (dt > 0 and finite; the base class checks). Internally it may sub-step (an SPH
///   solver takes CFL steps) but after the call its state is the state at `timeSeconds()`.
/// - **Particles.** `particles()` returns a read-only, zero-copy view of parallel arrays
///   (ids, positions, velocities) of the motion particles at the current time. The view is
///   valid until the next `advance()` or the driver's destruction. It may be empty.
/// - **Ids.** An id is stable while its particle lives and is never reused in one run: a
///   respawned particle gets a fresh id, so a trajectory never jumps. Ids below 2^48 are
///   guaranteed to survive a CompositeDriver (which puts the driver index above them).
/// - **Velocities** are the true instantaneous velocities of the particles (world units per
///   second), not finite differences of capture frames, wherever the driver knows them.
/// - **End.** `finished()` turns true when the driver has no more motion to give (an
///   animation ended, a file ran out). The recorder also stops at the scene's duration.
/// - **Threads.** A driver is used from one thread at a time; it may use TBB internally.
///   The view's arrays may be read concurrently by many threads.
/// - **Surface.** A driver whose particles sample a moving mesh may expose it
///   (surfaceAtCurrentTime); the runner writes it as frames beside the particles.
/// - **Errors.** Construction and advance() throw il::Error subclasses (never exit); a
///   driver that cannot go on (NaN, file truncated) throws il::RuntimeFailure with the time.

#include <string>

#include "il/core/mesh.h"
#include "il/core/particle_view.h"

namespace il::drivers {

class MotionDriver {
 public:
  virtual ~MotionDriver() = default;

  /// @brief Advances the driver by `dtSeconds`.
  /// @throw ConfigError when dtSeconds is not finite and positive.
  void advance(double dtSeconds);

  /// Current motion particles; see the contract above.
  virtual ParticleView particles() const = 0;

  /// True when the driver has no more motion to give.
  virtual bool finished() const = 0;

  /// Human-readable kind, e.g. "rigid", "replay", "composite".
  virtual std::string kind() const = 0;

  /// @brief The moving surface at the current time, in the world frame, for visual frames
  /// (a posed character, a keyframed mesh); null for drivers without one (fluid, replayed
  /// particles). Valid until the next advance().
  virtual const TriangleMesh* surfaceAtCurrentTime() const { return nullptr; }

  /// Seconds since the driver started.
  double timeSeconds() const { return timeSeconds_; }

 protected:
  /// Moves the state from timeSeconds() to timeSeconds() + dtSeconds. Called by advance(),
  /// which updates the clock afterwards.
  virtual void onAdvance(double dtSeconds) = 0;

 private:
  double timeSeconds_ = 0.0;
};

}  // namespace il::drivers
