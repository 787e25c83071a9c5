#include "il/scenes/driver_frames.h"

#include <string>

#include "il/drivers/composite_driver.h"

namespace il::scenes {

DriverFrames::DriverFrames(std::filesystem::path directory, double framesPerSecond,
                           const drivers::MotionDriver& root)
    : schedule_(framesPerSecond) {
  const std::vector<const drivers::MotionDriver*> leaves = drivers::driversOf(root);
  for (std::size_t i = 0; i < leaves.size(); ++i) {
    if (leaves[i]->kind() == "sph") continue;
    const std::filesystem::path dir = directory / ("particles_" + std::to_string(i));
    series_.push_back({leaves[i], vtk::FrameSeries(dir, "motion"), vtk::FrameSeries(dir, "mesh")});
  }
}

void DriverFrames::write(double seconds) {
  if (series_.empty()) return;
  const std::optional<std::size_t> frame = schedule_.due(seconds);
  if (!frame) return;
  for (Series& s : series_) {
    const ParticleView view = s.driver->particles();
    vtk::writeParticles(s.motion.framePath(*frame), view.ids, view.positions, view.velocities);
    s.motion.add(*frame, seconds);
    if (const TriangleMesh* surface = s.driver->surfaceAtCurrentTime()) {
      vtk::writeMesh(s.mesh.framePath(*frame), *surface);
      s.mesh.add(*frame, seconds);
    }
  }
}

}  // namespace il::scenes
