#pragma once
/// @file
/// @brief Visual frames of a run's motion drivers, as ParaView time series.

#include <filesystem>
#include <memory>
#include <vector>

#include "il/core/vtk.h"
#include "il/drivers/motion_driver.h"

namespace il::scenes {

/// @brief Writes, at `framesPerSecond`, what every driver of a run moves: for driver i (a
/// child of a CompositeDriver, or the single driver as 0) into `<dir>/particles_<i>/`, its
/// motion particles (`motion_NNNNNN.vtk`: points with velocity and id) and, for drivers
/// with a surface (skinned characters, keyframed meshes), the posed mesh
/// (`mesh_NNNNNN.vtk`), each series indexed for ParaView with its times in seconds
/// (`motion.vtk.series`, `mesh.vtk.series`). SPH drivers are left out: they write their
/// own fluid frames, with density and pressure, into the same folder.
///
/// Decision: the particles of every driver are written, not only the surfaces, because they
/// are what the sensors saw; a surface alone would not show a replayed trajectory or which
/// samples of a mesh were tracked.
class DriverFrames {
 public:
  /// `root` must outlive this object.
  DriverFrames(std::filesystem::path directory, double framesPerSecond,
               const drivers::MotionDriver& root);

  /// Writes the frames due at `seconds` (the drivers' time); call after every capture step,
  /// at t = 0 too.
  void write(double seconds);

 private:
  struct Series {
    const drivers::MotionDriver* driver;
    vtk::FrameSeries motion, mesh;
  };
  vtk::FrameSchedule schedule_;
  std::vector<Series> series_;
};

}  // namespace il::scenes
