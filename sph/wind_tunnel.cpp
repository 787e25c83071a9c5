#include "il/sph/wind_tunnel.h"

#include <cmath>
#include <sstream>

#include "il/core/error.h"
#include "il/sph/fluid_fill.h"
#include "il/sph/solver.h"

namespace il::sph {

void WindTunnelSettings::validate(const std::string& path) const {
  if (!min.allFinite()) throw ConfigError(path + "/min: must be finite");
  if (!max.allFinite()) throw ConfigError(path + "/max: must be finite");
  if (!(min.array() < max.array()).all())
    throw ConfigError(path + "/max: must exceed min on every axis");
  if (!std::isfinite(speed_metres_per_second) || speed_metres_per_second <= 0) {
    std::ostringstream os;
    os << path << "/speed_metres_per_second: must be finite and > 0, got "
       << speed_metres_per_second;
    throw ConfigError(os.str());
  }
  if (buffer_layers < 1)
    throw ConfigError(path + "/buffer_layers: must be >= 1, got " + std::to_string(buffer_layers));
  if (walls != "slip" && walls != "none")
    throw ConfigError(path + "/walls: is '" + walls +
                      "' (valid: slip, none; periodic walls are not supported)");
}

TriangleMesh makeTunnelWalls(const Aabb& in, float overhang) {
  const float x0 = in.min().x() - overhang, x1 = in.max().x() + overhang;
  const float y0 = in.min().y(), y1 = in.max().y(), z0 = in.min().z(), z1 = in.max().z();
  TriangleMesh m;
  const auto quad = [&](Vec3f a, Vec3f b, Vec3f c, Vec3f d) {
    const auto base = std::uint32_t(m.vertices.size());
    m.vertices.insert(m.vertices.end(), {a, b, c, d});
    m.triangles.push_back({base, base + 1, base + 2});
    m.triangles.push_back({base, base + 2, base + 3});
  };
  // Normals point into the tunnel (the fluid side); the solver does not rely on it.
  quad({x0, y0, z0}, {x1, y0, z0}, {x1, y1, z0}, {x0, y1, z0});  // floor
  quad({x0, y0, z1}, {x0, y1, z1}, {x1, y1, z1}, {x1, y0, z1});  // ceiling
  quad({x0, y0, z0}, {x0, y0, z1}, {x1, y0, z1}, {x1, y0, z0});  // y = min
  quad({x0, y1, z0}, {x1, y1, z0}, {x1, y1, z1}, {x0, y1, z1});  // y = max
  return m;
}

WindTunnel::WindTunnel(const WindTunnelSettings& settings, Solver& solver)
    : settings_(settings),
      radius_(float(solver.settings().particle_radius)),
      spacing_(2.0 * solver.settings().particle_radius) {
  const Aabb in(settings.min.cast<float>(), settings.max.cast<float>());
  if (settings.walls == "slip") {
    wallIndex_ =
        solver.addBoundary(makeTunnelWalls(in, float(settings.buffer_layers + 2) * float(spacing_)),
                           "wind_tunnel_walls");
  }
  const float d = float(spacing_);
  const int ny = int(std::floor((in.sizes().y() + 1e-4f * d) / d));
  const int nz = int(std::floor((in.sizes().z() + 1e-4f * d) / d));
  for (int z = 0; z < nz; ++z)
    for (int y = 0; y < ny; ++y)
      layer_.push_back(in.min() + Vec3f(radius_, radius_ + float(y) * d, radius_ + float(z) * d));
}

std::size_t WindTunnel::fill(Solver& solver) {
  Aabb box(settings_.min.cast<float>(), settings_.max.cast<float>());
  if (!settings_.fill) box.max().x() = box.min().x() + float(settings_.buffer_layers * spacing_);
  // The tunnel's walls are hollow (the fluid is between them); everything else is solid.
  std::vector<std::uint8_t> solid(solver.boundaryCount(), 1);
  if (wallIndex_ < solid.size()) solid[wallIndex_] = 0;
  return addFluidBlockAvoidingBoundaries(
      solver, box, Vec3f(float(settings_.speed_metres_per_second), 0, 0), 1.5f * radius_, solid);
}

std::size_t WindTunnel::apply(Solver& solver, std::vector<ParticleId>& born) {
  const float u = float(settings_.speed_metres_per_second);
  const Vec3f inlet(u, 0, 0);
  const float bufferEnd = float(settings_.min.x() + settings_.buffer_layers * spacing_);
  const auto x = solver.positions();
  const auto v = solver.mutableVelocities();
  for (std::size_t i = 0; i < x.size(); ++i)
    if (x[i].x() < bufferEnd) v[i] = inlet;
  // Layer k (k >= 1; layer 0 is the initial fill) enters at t_k = k 2r / u.
  const double now = solver.timeSeconds(), interval = spacing_ / settings_.speed_metres_per_second;
  const std::size_t before = born.size();
  while (double(nextLayer_) * interval <= now) {
    const float dx =
        float(settings_.speed_metres_per_second * (now - double(nextLayer_) * interval));
    for (const Vec3f& p : layer_) born.push_back(solver.addParticle(p + Vec3f(dx, 0, 0), inlet));
    ++nextLayer_;
  }
  return born.size() - before;
}

Aabb WindTunnel::domain() const {
  Aabb box(settings_.min.cast<float>(), settings_.max.cast<float>());
  box.min().x() -= float(spacing_);
  // Walls keep particles in y and z; the slack only spares those the leak guard holds at r.
  box.min().y() -= radius_;
  box.min().z() -= radius_;
  box.max().y() += radius_;
  box.max().z() += radius_;
  return box;
}

double WindTunnel::particlesPerSecond() const {
  return double(layer_.size()) * settings_.speed_metres_per_second / spacing_;
}

}  // namespace il::sph
