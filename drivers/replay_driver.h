#pragma once
/// @file
/// @brief Plays back a trajectory file (drivers/trajectory_file.h) as a motion driver.

#include <filesystem>
#include <string>
#include <vector>

#include "il/drivers/motion_driver.h"
#include "il/drivers/trajectory_file.h"

namespace il::drivers {

/// @brief Settings of a ReplayDriver (scene JSON keys are these field names).
struct ReplaySettings {
  /// File time = driver time + offset (s): an offset of 2 starts playback at the file's 2 s.
  double time_offset_seconds = 0.0;
  /// A file time within this many seconds of a frame's time counts as that frame's time,
  /// so that a clock summed from steps of dt lands on frames written at k * dt despite
  /// rounding. Must be far below the spacing of the frames.
  double time_tolerance_seconds = 1e-9;

  /// @brief Reports the first invalid field.
  /// @param path prefix of the names in the message, e.g. "scene.drivers[0]".
  /// @throw ConfigError naming the field when the offset is not finite or the tolerance
  ///        is negative or not finite.
  void validate(const std::string& path = "/driver") const;
};

/// @brief Streams a trajectory file and exposes its particles at the driver's time.
///
/// Only the two frames that bracket the current file time are in memory; each frame is
/// sorted by id once when it is read. At file time f:
/// - before the first frame: an empty view;
/// - at a frame's time (within the tolerance): that frame's particles, exactly as stored
///   (zero-copy, in id order);
/// - strictly between frames a and b: the particles present in both, positions and
///   velocities interpolated linearly with weight (f - t_a) / (t_b - t_a), in id order.
///   A particle in only one of the two frames is omitted (it is being born or dying);
/// - after the last frame: an empty view.
///
/// The file may still be being written: each advance polls it for frames appended since.
/// finished() is true once f has reached the last frame of the file read so far and no
/// further complete frame is there (an empty file is finished at once); a later advance
/// that finds new frames makes it false again.
class ReplayDriver : public MotionDriver {
 public:
  /// @brief Opens `file` and positions playback at driver time 0.
  /// @throw ConfigError from settings.validate("driver").
  /// @throw IoError naming the file when it cannot be opened or is corrupt.
  explicit ReplayDriver(std::filesystem::path file, ReplaySettings settings = {});

  ParticleView particles() const override { return view_; }
  bool finished() const override;
  std::string kind() const override { return "replay"; }

  /// File time of the current state (s): timeSeconds() + time_offset_seconds.
  double fileTimeSeconds() const { return timeSeconds() + settings_.time_offset_seconds; }
  const std::filesystem::path& file() const { return reader_.path(); }
  const ReplaySettings& settings() const { return settings_; }

 protected:
  /// @throw RuntimeFailure with the time and the file when a frame is corrupt.
  void onAdvance(double dtSeconds) override;

 private:
  /// Reads frames until `later_` lies after `fileTime`, then rebuilds the view.
  void moveTo(double fileTime);
  /// Reads the next frame into `frame`, sorted by id; false at the current end of data.
  bool readSorted(TrajectoryFrame& frame);

  ReplaySettings settings_;
  TrajectoryReader reader_;
  TrajectoryFrame earlier_;  // last frame at or before the file time
  TrajectoryFrame later_;    // first frame after it
  bool haveEarlier_ = false;
  bool haveLater_ = false;

  std::vector<std::size_t> order_;  // reused sort permutation
  std::vector<std::size_t> matchEarlier_, matchLater_;
  std::vector<ParticleId> ids_;  // interpolated state between frames
  std::vector<Vec3f> positions_;
  std::vector<Vec3f> velocities_;
  ParticleView view_;
};

}  // namespace il::drivers
