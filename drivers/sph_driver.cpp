#include "il/drivers/sph_driver.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

#include "il/core/error.h"
#include "il/sph/boundary.h"
#include "il/sph/fluid_fill.h"
#include "il/sph/memory_budget.h"
#include "il/sph/particle_vtk.h"

namespace il::drivers {
namespace {

constexpr ParticleId kVacant = ~ParticleId(0);

std::string indexed(const std::string& path, const char* key, std::size_t i) {
  return path + "/" + key + "/" + std::to_string(i);
}

// Distance (m) between two boxes, 0 where they touch or overlap.
double gapBetween(const Vec3d& aMin, const Vec3d& aMax, const Vec3d& bMin, const Vec3d& bMax) {
  const Vec3d gap = (bMin - aMax).cwiseMax(aMin - bMax).cwiseMax(0.0);
  return gap.norm();
}

std::string boxText(const Vec3d& min, const Vec3d& max) {
  std::ostringstream os;
  os << "min (" << min.transpose() << "), max (" << max.transpose() << ")";
  return os.str();
}

// Fluid that starts or is born out of the kill box's reach is deleted at once: a scene
// whose only fluid source is such a one would run to the end with no fluid and say nothing.
void requireInsideKillBox(const SphDriverSettings& s, const std::string& path) {
  const sph::RegionBox& k = *s.kill_box;
  const std::string killBox = " lies outside kill_box (" + boxText(k.min, k.max) +
                              "): every particle would be deleted as it is born";
  for (std::size_t i = 0; i < s.fluid_blocks.size(); ++i) {
    const SphFluidBlock& b = s.fluid_blocks[i];
    // Lattice sites sit one radius inside the block, so a block that only touches is out.
    const bool overlaps =
        (b.min.array() < k.max.array()).all() && (b.max.array() > k.min.array()).all();
    if (!overlaps) throw ConfigError(indexed(path, "fluid_blocks", i) + killBox);
  }
  // Particles are born up to 2r ahead of their site and move less than 2r in the step
  // before the sinks first see them: beyond 4r from the kill box none can get in.
  const double reach = 4.0 * s.solver.particle_radius;
  for (std::size_t i = 0; i < s.emitters.size(); ++i) {
    double gap = 0.0;
    if (const auto* box = std::get_if<sph::BoxEmitterSettings>(&s.emitters[i])) {
      gap = gapBetween(box->min, box->max, k.min, k.max);
    } else {
      const auto& nozzle = std::get<sph::NozzleEmitterSettings>(s.emitters[i]);
      gap = gapBetween(nozzle.centre, nozzle.centre, k.min, k.max) - nozzle.radius_metres;
    }
    if (gap > reach) throw ConfigError(indexed(path, "emitters", i) + killBox);
  }
}

}  // namespace

void SphDriverSettings::validate(const std::string& path) const {
  solver.validate(path + "/solver");
  for (std::size_t i = 0; i < fluid_blocks.size(); ++i) {
    const SphFluidBlock& b = fluid_blocks[i];
    sph::RegionBox{b.min, b.max}.validate(indexed(path, "fluid_blocks", i));
    if (!b.velocity.allFinite())
      throw ConfigError(indexed(path, "fluid_blocks", i) + "/velocity: must be finite");
  }
  for (std::size_t i = 0; i < emitters.size(); ++i) {
    std::visit([&](const auto& e) { e.validate(indexed(path, "emitters", i)); }, emitters[i]);
  }
  for (std::size_t i = 0; i < sinks.size(); ++i) sinks[i].validate(indexed(path, "sinks", i));
  if (kill_box) {
    kill_box->validate(path + "/kill_box");
    requireInsideKillBox(*this, path);
  }
  if (wind_tunnel) {
    wind_tunnel->validate(path + "/wind_tunnel");
    if (!solver.gravity.isZero()) {
      std::ostringstream os;
      os << path << "/solver/gravity: must be [0, 0, 0] in a wind tunnel, got ["
         << solver.gravity.x() << ", " << solver.gravity.y() << ", " << solver.gravity.z() << "]";
      throw ConfigError(os.str());
    }
  }
  if (!stirrer_keyframes.empty()) {
    RigidDriverSettings keys;
    keys.keyframes = stirrer_keyframes;
    keys.particle_count = 1;
    keys.validate(path + "/stirrer");
  }
  if (!std::isfinite(duration_seconds) || duration_seconds < 0)
    throw ConfigError(path + "/duration_seconds: must be finite and >= 0");
  if (!std::isfinite(frames_per_second) || frames_per_second < 0)
    throw ConfigError(path + "/frames_per_second: must be finite and >= 0");
}

SphDriver::SphDriver(SphDriverSettings settings, std::vector<SphBoundaryMesh> boundaries,
                     std::optional<TriangleMesh> stirrerMesh)
    : settings_(std::move(settings)),
      rng_(settings_.seed),
      frameSchedule_(settings_.frames_per_second) {
  settings_.validate("/driver");
  if (stirrerMesh.has_value() != !settings_.stirrer_keyframes.empty())
    throw ConfigError("/driver/stirrer: a stirrer needs both a mesh and keyframes");
  requireSolidsInsideTunnel(boundaries);
  requireSceneMemory(boundaries, stirrerMesh);
  solver_ = std::make_unique<sph::Solver>(settings_.solver);
  flow_ = std::make_unique<sph::FlowControl>();
  sph::Solver& s = *solver_;

  std::vector<std::uint8_t> solid;
  for (const SphBoundaryMesh& b : boundaries) {
    s.addBoundary(b.mesh, b.name);
    solid.push_back(b.container ? 0 : 1);
  }
  if (stirrerMesh) {
    RigidDriverSettings keys;
    keys.keyframes = settings_.stirrer_keyframes;
    keys.particle_count = 1;  // the rigid driver only serves as the keyframe interpolator
    keys.seed = settings_.seed;
    stirrer_ = std::make_unique<RigidDriver>(*stirrerMesh, keys);
    stirrerIndex_ = s.addBoundary(*stirrerMesh, "stirrer");
    solid.push_back(1);
    updateStirrer();
  }
  std::unique_ptr<sph::WindTunnel> tunnel;
  if (settings_.wind_tunnel) {
    tunnel = std::make_unique<sph::WindTunnel>(*settings_.wind_tunnel, s);
    solid.resize(s.boundaryCount(), 0);  // the tunnel's walls are hollow
  }
  const float clearance = 1.5f * float(settings_.solver.particle_radius);
  for (const SphFluidBlock& b : settings_.fluid_blocks) {
    sph::addFluidBlockAvoidingBoundaries(s, Aabb(b.min.cast<float>(), b.max.cast<float>()),
                                         b.velocity.cast<float>(), clearance, solid);
  }
  if (tunnel) tunnel->fill(s);

  for (const SphEmitterSettings& e : settings_.emitters) {
    const double r = settings_.solver.particle_radius;
    if (const auto* box = std::get_if<sph::BoxEmitterSettings>(&e)) {
      flow_->addEmitter(std::make_unique<sph::BoxEmitter>(*box, r));
    } else {
      flow_->addEmitter(
          std::make_unique<sph::NozzleEmitter>(std::get<sph::NozzleEmitterSettings>(e), r));
    }
  }
  flow_->setSinks(sph::ParticleSinks(settings_.sinks, settings_.kill_box));
  if (tunnel) flow_->setWindTunnel(std::move(tunnel));
  flow_->attach(s);
  flow_->apply(s);  // what is due at t = 0 (the first nozzle layers), and the sinks

  // First choice: a seeded sample of the fluid present at t = 0 (partial Fisher-Yates over
  // the particles in id order, so that the solver's memory order does not matter).
  std::vector<ParticleId> pool(s.ids().begin(), s.ids().end());
  std::sort(pool.begin(), pool.end());
  // Slots exist only for particles that were there to fill them (updateTracked appends the
  // rest as fluid is born), so that a count far above the fluid ever present costs nothing.
  const std::size_t want = std::min<std::size_t>(settings_.tracked_particle_count, pool.size());
  slots_.resize(want);
  for (std::size_t k = 0; k < want; ++k) {
    std::swap(pool[k], pool[k + rng_.below(pool.size() - k)]);
    slots_[k] = pool[k];
  }
  flow_->takeBorn();  // the t = 0 fluid is in the pool already
  updateTracked();
  if (settings_.frames_per_second > 0 && !settings_.frames_directory.empty()) {
    fluidFrames_ = std::make_unique<vtk::FrameSeries>(settings_.frames_directory, "fluid");
    boundaryFrames_ = std::make_unique<vtk::FrameSeries>(settings_.frames_directory, "boundary");
  }
  writeDueFrames();
}

SphDriver::~SphDriver() = default;

ParticleView SphDriver::particles() const {
  if (settings_.tracked_particle_count == 0) return solver_->view();
  return {ids_, positions_, velocities_};
}

bool SphDriver::finished() const {
  return settings_.duration_seconds > 0 && timeSeconds() >= settings_.duration_seconds - 1e-9;
}

void SphDriver::onAdvance(double dt) {
  solver_->advance(dt);
  if (stirrer_) {
    stirrer_->advance(dt);
    updateStirrer();
  }
  updateTracked();
  writeDueFrames();
}

void SphDriver::requireSolidsInsideTunnel(const std::vector<SphBoundaryMesh>& boundaries) const {
  // A solid that sticks out of the tunnel is cut by its walls (the flow sees part of it);
  // one that reaches into the inlet's buffer has its fluid neighbours reset to the inlet
  // velocity every step. Both ran before without a word.
  const auto& tunnel = settings_.wind_tunnel;
  if (!tunnel) return;
  const double r = settings_.solver.particle_radius;
  const Vec3d lo = tunnel->min, hi = tunnel->max;
  const double bufferEnd = lo.x() + 2.0 * r * tunnel->buffer_layers;
  auto box = [](const Vec3d& a, const Vec3d& b) {
    std::ostringstream os;
    os.precision(4);
    os << "[" << a.x() << ", " << a.y() << ", " << a.z() << "] to [" << b.x() << ", " << b.y()
       << ", " << b.z() << "]";
    return os.str();
  };
  for (const SphBoundaryMesh& b : boundaries) {
    if (b.container || b.mesh.vertices.empty()) continue;
    const Aabb bounds = b.mesh.bounds();
    const Vec3d bl = bounds.min().cast<double>(), bh = bounds.max().cast<double>();
    const bool outside = (bl.array() < lo.array() - r).any() || (bh.array() > hi.array() + r).any();
    if (outside)
      throw ConfigError("/driver/wind_tunnel: the solid '" + b.name + "' (" + box(bl, bh) +
                        ") sticks out of the tunnel (" + box(lo, hi) +
                        "): enlarge the tunnel or make the object smaller");
    if (bl.x() < bufferEnd)
      throw ConfigError("/driver/wind_tunnel: the solid '" + b.name + "' (" + box(bl, bh) +
                        ") reaches into the inlet buffer (x < " + std::to_string(bufferEnd) +
                        " m, buffer_layers 2r behind the inlet at x = " + std::to_string(lo.x()) +
                        "): move the tunnel's min x upstream");
  }
}

void SphDriver::requireSceneMemory(const std::vector<SphBoundaryMesh>& boundaries,
                                   const std::optional<TriangleMesh>& stirrerMesh) const {
  // The solver checks each piece as it is added; this checks the whole scene first, so that
  // a fluid that cannot fit is refused at once, not after minutes of sampling the walls.
  // Upper bounds: the blocks and the tunnel as full lattices (sites near solids are left
  // out later); the tunnel's walls as its interior's surface.
  const double r = settings_.solver.particle_radius;
  double fluid = 0, boundary = 0;
  for (const SphBoundaryMesh& b : boundaries) boundary += sph::boundaryParticleEstimate(b.mesh, r);
  if (stirrerMesh) boundary += sph::boundaryParticleEstimate(*stirrerMesh, r);
  for (const SphFluidBlock& b : settings_.fluid_blocks) {
    fluid += sph::latticeSiteCount(Aabb(b.min.cast<float>(), b.max.cast<float>()), r);
  }
  if (const auto& tunnel = settings_.wind_tunnel) {
    const Aabb interior(tunnel->min.cast<float>(), tunnel->max.cast<float>());
    boundary += sph::boundaryParticleEstimate(sph::makeBoxMesh(interior), r);
    if (tunnel->fill) fluid += sph::latticeSiteCount(interior, r);
  }
  sph::requireMemory(settings_.solver, sph::estimateMemory(settings_.solver, fluid, boundary),
                     "the scene at t = 0", false);
}

void SphDriver::updateStirrer() {
  solver_->setBoundaryTransform(stirrerIndex_, stirrer_->worldFromObject(),
                                stirrer_->linearVelocity(), stirrer_->angularVelocity());
}

void SphDriver::updateTracked() {
  std::vector<ParticleId> born = flow_->takeBorn();
  if (settings_.tracked_particle_count == 0) return;
  const auto ids = solver_->ids();
  indexOfId_.assign(solver_->particles().nextId(), -1);
  for (std::size_t i = 0; i < ids.size(); ++i) indexOfId_[ids[i]] = std::int64_t(i);

  // Fresh fluid for the slots whose particle died: a seeded random pick among the particles
  // emitted since the previous capture step that are still alive.
  std::erase_if(born, [&](ParticleId id) { return indexOfId_[id] < 0; });
  std::size_t next = 0;
  auto pick = [&] {
    std::swap(born[next], born[next + rng_.below(born.size() - next)]);
    return born[next++];
  };
  for (ParticleId& slot : slots_) {
    if (slot != kVacant && indexOfId_[slot] >= 0) continue;
    slot = kVacant;
    if (next < born.size()) slot = pick();
  }
  while (slots_.size() < settings_.tracked_particle_count && next < born.size())
    slots_.push_back(pick());

  const auto x = solver_->positions();
  const auto v = solver_->velocities();
  ids_.clear();
  positions_.clear();
  velocities_.clear();
  for (ParticleId id : slots_) {
    if (id == kVacant) continue;
    const auto i = std::size_t(indexOfId_[id]);
    ids_.push_back(id);
    positions_.push_back(x[i]);
    velocities_.push_back(v[i]);
  }
}

void SphDriver::writeDueFrames() {
  if (!fluidFrames_) return;
  // The solver's clock, not timeSeconds(): onAdvance runs before MotionDriver moves that
  // on, and the frame holds the solver's state (with the driver's time, every frame was
  // labelled one capture step early).
  const double t = solver_->timeSeconds();
  const std::optional<std::size_t> frame = frameSchedule_.due(t);
  if (!frame) return;
  ++framesWritten_;
  sph::writeParticlesVtk(fluidFrames_->framePath(*frame), *solver_);
  fluidFrames_->add(*frame, t);
  if (*frame == 0 || stirrer_) {
    sph::writeBoundaryVtk(boundaryFrames_->framePath(*frame), *solver_);
    boundaryFrames_->add(*frame, t);
  }
}

}  // namespace il::drivers
