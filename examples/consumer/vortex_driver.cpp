#include "vortex_driver.h"

#include <cmath>
#include <memory>

VortexDriver::VortexDriver(const VortexSettings& settings, const il::TriangleMesh& object,
                           std::uint64_t seed)
    : settings_(settings), rng_(seed) {
  const il::Aabb box = object.bounds();
  axis_ = box.center();
  radius_ = static_cast<float>(settings.radius) * box.sizes().head<2>().maxCoeff();
  bottom_ = box.min().z();
  top_ = box.max().z() + 0.5f * box.sizes().z();
  ids_.resize(settings.particle_count);
  positions_.resize(settings.particle_count);
  velocities_.resize(settings.particle_count);
  for (std::size_t i = 0; i < ids_.size(); ++i) {
    spawn(i, static_cast<float>(rng_.uniform(bottom_, top_)));
  }
}

il::Vec3f VortexDriver::velocityAt(const il::Vec3f& p) const {
  const float w = static_cast<float>(settings_.angular_speed);
  return {-w * (p.y() - axis_.y()), w * (p.x() - axis_.x()),
          static_cast<float>(settings_.rise_speed)};
}

void VortexDriver::spawn(std::size_t slot, float z) {
  ids_[slot] = nextId_++;  // a new id: the trajectory of the old particle ends here
  const double r = radius_ * std::sqrt(rng_.uniform(0.0, 1.0));
  const double a = rng_.uniform(0.0, 2.0 * 3.141592653589793);
  positions_[slot] = {axis_.x() + static_cast<float>(r * std::cos(a)),
                      axis_.y() + static_cast<float>(r * std::sin(a)), z};
  velocities_[slot] = velocityAt(positions_[slot]);
}

void VortexDriver::onAdvance(double dt) {
  // Exact solution: a rotation about the axis by w dt and a rise by v dt.
  const double angle = settings_.angular_speed * dt;
  const float c = static_cast<float>(std::cos(angle)), s = static_cast<float>(std::sin(angle));
  for (std::size_t i = 0; i < ids_.size(); ++i) {
    il::Vec3f& p = positions_[i];
    const float x = p.x() - axis_.x(), y = p.y() - axis_.y();
    p = {axis_.x() + c * x - s * y, axis_.y() + s * x + c * y,
         p.z() + static_cast<float>(settings_.rise_speed * dt)};
    if (p.z() > top_) spawn(i, bottom_);
    velocities_[i] = velocityAt(p);
  }
}

void registerVortex(il::scenes::DriverRegistry& registry) {
  registry.add("vortex", [](il::scenes::ObjectReader& r, const il::scenes::DriverLoadContext&) {
    VortexSettings s;
    r.optional("particle_count", s.particle_count);
    r.optional("angular_speed", s.angular_speed);
    r.optional("rise_speed", s.rise_speed);
    r.optional("radius", s.radius);
    if (s.particle_count == 0) r.fail("particle_count", "must be > 0");
    if (!std::isfinite(s.angular_speed)) r.fail("angular_speed", "must be finite");
    if (!(s.rise_speed > 0) || !std::isfinite(s.rise_speed)) r.fail("rise_speed", "must be > 0");
    if (!(s.radius > 0) || !std::isfinite(s.radius)) r.fail("radius", "must be > 0");
    return il::scenes::DriverFactory([s](const il::scenes::DriverBuildContext& ctx) {
      return std::make_unique<VortexDriver>(s, *ctx.object, ctx.seed);
    });
  });
}
