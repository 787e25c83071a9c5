#pragma once
// A custom motion driver, "vortex": particles swirl about a vertical axis through the
// observed object while they rise, and a particle that leaves the top is replaced at the
// bottom with a new id (the MotionDriver contract, il/drivers/motion_driver.h).

#include <cstdint>
#include <vector>

#include "il/core/random.h"
#include "il/drivers/motion_driver.h"
#include "il/scenes/driver_registry.h"

struct VortexSettings {
  std::size_t particle_count = 2000;
  double angular_speed = 2.0;  ///< rad/s about the axis
  double rise_speed = 0.5;     ///< m/s upwards
  double radius = 1.0;         ///< outer radius of the swirl, in object extents
};

class VortexDriver : public il::drivers::MotionDriver {
 public:
  VortexDriver(const VortexSettings& settings, const il::TriangleMesh& object, std::uint64_t seed);

  il::ParticleView particles() const override { return {ids_, positions_, velocities_}; }
  bool finished() const override { return false; }  // the scene's duration ends the capture
  std::string kind() const override { return "vortex"; }

 protected:
  void onAdvance(double dt) override;

 private:
  void spawn(std::size_t slot, float z);
  il::Vec3f velocityAt(const il::Vec3f& p) const;

  VortexSettings settings_;
  il::Vec3f axis_;  // a point on the axis (x, y); z unused
  float bottom_, top_, radius_;
  il::Rng rng_;
  il::ParticleId nextId_ = 0;
  std::vector<il::ParticleId> ids_;
  std::vector<il::Vec3f> positions_, velocities_;
};

/// Adds the "vortex" type to `registry`: keys particle_count, angular_speed, rise_speed,
/// radius, each checked with an error naming the scene file and JSON path.
void registerVortex(il::scenes::DriverRegistry& registry);
