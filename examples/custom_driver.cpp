/// @file
/// @brief Plugging your own simulator in: a ballistic spray written as a MotionDriver,
/// saved as a trajectory file and replayed.
///
/// Usage: example_custom_driver [trajectory file]   (default: a file in the temp folder)
///
/// What the MotionDriver contract asks of you (drivers/motion_driver.h):
///  1. keep your particles as parallel arrays (ids, positions, velocities) and return a
///     view of them from particles(): no copy, no per-particle virtual call;
///  2. move the state forward by exactly dt in onAdvance() (sub-step inside if you need
///     to); the base class checks dt and keeps the clock;
///  3. never reuse an id: a particle that respawns gets a fresh one, so that the
///     recorder never sees a trajectory jump;
///  4. report true velocities, not differences between frames;
///  5. say when you are done in finished().

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "il/core/random.h"
#include "il/drivers/motion_driver.h"
#include "il/drivers/replay_driver.h"
#include "il/drivers/trajectory_file.h"

namespace {

using il::ParticleId;
using il::ParticleView;
using il::Vec3f;

/// Droplets shot upwards from a nozzle at the origin, falling under gravity; a droplet that
/// reaches the floor (z = 0) is replaced by a new one with a new id.
class SprayDriver : public il::drivers::MotionDriver {
 public:
  SprayDriver(std::size_t droplets, double durationSeconds, std::uint64_t seed)
      : duration_(durationSeconds), rng_(seed) {
    ids_.resize(droplets);
    positions_.resize(droplets);
    velocities_.resize(droplets);
    for (std::size_t i = 0; i < droplets; ++i) spawn(i, /*staggered=*/true);
  }

  ParticleView particles() const override { return {ids_, positions_, velocities_}; }
  // A clock summed from 25 ms steps ends an ulp short of 2 s; the nanosecond of slack
  // keeps that from costing one extra step.
  bool finished() const override { return timeSeconds() >= duration_ - 1e-9; }
  std::string kind() const override { return "spray"; }

 protected:
  void onAdvance(double dt) override {
    // Ballistic motion has a closed form, so one exact step per call; a real solver would
    // take as many sub-steps as its stability needs here.
    const Vec3f g(0.f, 0.f, -9.81f);
    const float h = static_cast<float>(dt);
    for (std::size_t i = 0; i < ids_.size(); ++i) {
      positions_[i] += h * velocities_[i] + 0.5f * h * h * g;
      velocities_[i] += h * g;
      if (positions_[i].z() < 0.f) spawn(i, false);  // contract point 3: a fresh id
    }
  }

 private:
  /// Puts a new droplet, with a new id, into array slot `slot`.
  void spawn(std::size_t slot, bool staggered) {
    ids_[slot] = nextId_++;
    const double angle = rng_.uniform(0.0, 2.0 * 3.141592653589793);
    const double spread = rng_.uniform(0.0, 1.0);
    velocities_[slot] = Vec3f(static_cast<float>(spread * std::cos(angle)),
                              static_cast<float>(spread * std::sin(angle)),
                              static_cast<float>(rng_.uniform(3.0, 4.0)));
    positions_[slot] = Vec3f(0.f, 0.f, 0.f);
    if (staggered) {
      // Start the first droplets part-way along their flight so that the spray is already
      // developed at t = 0 instead of leaving the nozzle as one clump.
      const float tau = static_cast<float>(rng_.uniform(0.0, 0.6));
      const Vec3f g(0.f, 0.f, -9.81f);
      positions_[slot] = tau * velocities_[slot] + 0.5f * tau * tau * g;
      velocities_[slot] += tau * g;
    }
  }

  double duration_;
  il::Rng rng_;
  ParticleId nextId_ = 0;
  std::vector<ParticleId> ids_;
  std::vector<Vec3f> positions_, velocities_;
};

double meanSpeed(const ParticleView& view) {
  double sum = 0.0;
  for (const Vec3f& v : view.velocities) sum += v.norm();
  return view.empty() ? 0.0 : sum / static_cast<double>(view.size());
}

int run(const std::filesystem::path& file) {
  constexpr double kStepSeconds = 0.025;  // the recorder's default capture step
  constexpr double kDurationSeconds = 2.0;

  // 1. Run the simulator and save every capture step, t = 0 included.
  std::map<double, std::map<ParticleId, Vec3f>> saved;  // for the check below
  {
    SprayDriver spray(500, kDurationSeconds, 42);
    il::drivers::TrajectoryWriter writer(file);
    auto capture = [&] {
      const ParticleView view = spray.particles();
      writer.writeFrame(spray.timeSeconds(), view);
      auto& frame = saved[spray.timeSeconds()];
      for (std::size_t i = 0; i < view.size(); ++i) frame[view.ids[i]] = view.positions[i];
    };
    capture();
    while (!spray.finished()) {
      spray.advance(kStepSeconds);
      capture();
    }
    writer.close();
    std::printf("spray: %zu particles at t = %.3f s, mean speed %.3f m/s, %zu frames -> %s\n",
                spray.particles().size(), spray.timeSeconds(), meanSpeed(spray.particles()),
                writer.framesWritten(), file.string().c_str());
  }

  // 2. Replay the file at the same steps; at frame times replay is exact.
  il::drivers::ReplayDriver replay(file);
  double maxError = 0.0;
  std::size_t frames = 0;
  for (;;) {
    const ParticleView view = replay.particles();
    const auto it = saved.lower_bound(replay.timeSeconds() - 1e-9);
    if (it == saved.end() || view.size() != it->second.size()) {
      std::printf("replay: frame at t = %.3f s has %zu particles, expected %zu\n",
                  replay.timeSeconds(), view.size(), it == saved.end() ? 0 : it->second.size());
      return 1;
    }
    for (std::size_t i = 0; i < view.size(); ++i) {
      const auto p = it->second.find(view.ids[i]);
      if (p == it->second.end()) {
        std::printf("replay: unknown id %llu\n", static_cast<unsigned long long>(view.ids[i]));
        return 1;
      }
      maxError = std::max(maxError, static_cast<double>((p->second - view.positions[i]).norm()));
    }
    ++frames;
    if (replay.finished()) break;
    replay.advance(kStepSeconds);
  }
  std::printf("replay: %zu frames, max position error %.3g m\n", frames, maxError);
  return maxError == 0.0 && frames == saved.size() ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) {
  const std::filesystem::path file =
      argc > 1 ? std::filesystem::path(argv[1])
               : std::filesystem::temp_directory_path() / "il_custom_driver.iltraj";
  try {
    return run(file);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "example_custom_driver: %s\n", e.what());
    return 1;
  }
}
