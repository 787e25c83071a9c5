#include "il/sph/solver.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_reduce.h>

#include "il/core/error.h"
#include "il/sph/fluid_fill.h"
#include "il/sph/memory_budget.h"

namespace il::sph {

namespace {

using Range = tbb::blocked_range<std::size_t>;
constexpr std::size_t kNone = std::numeric_limits<std::size_t>::max();

// Lowest index with pred(i) true, kNone if none: deterministic whatever the threads.
template <class Pred>
std::size_t firstWhere(std::size_t n, Pred pred) {
  return tbb::parallel_reduce(
      Range(0, n), kNone,
      [&](const Range& r, std::size_t best) {
        for (std::size_t i = r.begin(); i != r.end() && i < best; ++i)
          if (pred(i)) return i;
        return best;
      },
      [](std::size_t a, std::size_t b) { return std::min(a, b); });
}

// Volume that gives a particle inside an infinite lattice of `spacing` density rho0.
float latticeVolume(const Kernel& kernel, float spacing) {
  const int reach = int(std::ceil(kernel.supportRadius() / spacing)) + 1;
  double sum = 0;
  for (int z = -reach; z <= reach; ++z)
    for (int y = -reach; y <= reach; ++y)
      for (int x = -reach; x <= reach; ++x)
        sum += kernel.W(Vec3f(float(x), float(y), float(z)).norm() * spacing);
  return float(1.0 / sum);
}

}  // namespace

Solver::Solver(SolverSettings settings, const PressureSolverRegistry& registry)
    : settings_(std::move(settings)),
      kernel_((settings_.validate("", &registry), settings_.kernel),
              float(settings_.supportRadius())),
      radius_(float(settings_.particle_radius)),
      support_(float(settings_.supportRadius())),
      volume_(float(settings_.particle_volume_factor) * latticeVolume(kernel_, 2.f * radius_)) {
  mass_ = float(settings_.rest_density) * volume_;
  pressure_ = registry.create(settings_.pressure_solver, settings_);
  if (settings_.viscosity_model == "standard") {
    if (settings_.viscosity > 0 || settings_.boundary_viscosity > 0)
      forces_.push_back(
          std::make_shared<ViscosityStandard>(settings_.viscosity, settings_.boundary_viscosity));
  } else if (settings_.viscosity > 0) {
    forces_.push_back(std::make_shared<ViscosityXSPH>(settings_.viscosity));
  }
  if (settings_.boundary_model == "distance") {
    wallIntegrals_ = std::make_unique<WallIntegrals>(kernel_, 2.f * radius_);
    wallPacking_ = wallIntegrals_->packingForRestDistance(
        radius_, float(settings_.boundary_rest_distance_factor) * radius_);
  }
  lastDt_ = settings_.max_time_step_seconds;
}

Solver::~Solver() = default;

std::size_t Solver::addFluidBlock(const Aabb& box, const Vec3f& velocity) {
  if (box.isEmpty() || !box.min().allFinite() || !box.max().allFinite())
    throw ConfigError("addFluidBlock: the box is empty or not finite");
  // Every boundary counts as hollow here (no inside test); the wall clearance is the one
  // of fluid_fill, so that both ways of placing fluid agree.
  return addFluidBlockAvoidingBoundaries(*this, box, velocity, 0.f,
                                         std::vector<std::uint8_t>(boundaries_.size(), 0));
}

ParticleId Solver::addParticle(const Vec3f& position, const Vec3f& velocity) {
  // Emitters add one particle at a time: the budget is checked whenever the fluid has grown
  // by 1/16 (at least 4096 particles) since the last check, a few times per doubling.
  if (fluid_.size() >= memoryCheckAt_) {
    const double n = double(fluid_.size()) + 1;
    requireMemory(settings_, estimateMemory(settings_, n, double(bx_.size())),
                  "a fluid of " + formatCount(n) + " particles", timeSeconds() > 0);
    memoryCheckAt_ = fluid_.size() + std::max<std::size_t>(4096, fluid_.size() / 16);
  }
  return fluid_.add(position, velocity, mass_);
}

void Solver::removeParticles(std::span<const std::uint8_t> keep) {
  const std::vector<std::uint32_t> map = fluid_.compact(keep);
  pressure_->remap(map);
}

std::size_t Solver::addBoundary(const TriangleMesh& mesh, const std::string& name) {
  const bool particles = !wallIntegrals_;
  requireMemory(settings_,
                estimateMemory(settings_, double(fluid_.size()),
                               double(bx_.size()) +
                                   (particles ? boundaryParticleEstimate(mesh, radius_) : 0.0)),
                "boundary '" + name + "' (" + formatCount(double(mesh.triangleCount())) +
                    " triangles, " + formatCount(mesh.area()) + " m^2)",
                false);
  // 1.5 r as SPlisHSPlasH's regular triangle sampling: finer than the fluid spacing 2r, so
  // that the boundary density has no holes a particle could slip through between samples.
  boundaries_.push_back(
      std::make_unique<BoundaryObject>(name, mesh, 1.5f * radius_, kernel_, particles));
  // Placed now, not at the next step: boundaryPositions() of a solver that has not stepped
  // yet (the t = 0 boundary frame a driver writes) must hold them. Their grid waits for
  // the step.
  placeBoundaryParticles();
  return boundaries_.size() - 1;
}

void Solver::setBoundaryTransform(std::size_t index, const Affine3f& worldFromObject,
                                  const Vec3f& linear, const Vec3f& angular) {
  if (index >= boundaries_.size())
    throw ConfigError("setBoundaryTransform: no boundary " + std::to_string(index) + " (have " +
                      std::to_string(boundaries_.size()) + ")");
  if (!worldFromObject.matrix().allFinite() || !linear.allFinite() || !angular.allFinite())
    throw ConfigError("setBoundaryTransform: boundary '" + boundaries_[index]->name() +
                      "' got a non-finite pose or velocity");
  boundaries_[index]->setMotion(worldFromObject, linear, angular);
  placeBoundaryParticles();
}

void Solver::addForce(std::shared_ptr<NonPressureForce> force) {
  if (force) forces_.push_back(std::move(force));
}

void Solver::addStepCallback(StepCallback callback) {
  if (callback) callbacks_.push_back(std::move(callback));
}

void Solver::updateBoundaryParticles() {
  if (!boundaryPlaced_) placeBoundaryParticles();
  if (!boundaryDirty_) return;
  boundaryGrid_.build(bx_, support_, /*markReach=*/true);
  boundaryDirty_ = false;
}

void Solver::placeBoundaryParticles() {
  boundaryPlaced_ = true;
  boundaryDirty_ = true;  // the grid follows at the next step
  std::size_t total = 0;
  for (const auto& b : boundaries_) total += b->size();
  bx_.resize(total);
  bv_.resize(total);
  bvol_.resize(total);
  bObject_.resize(total);
  bTriangle_.resize(total);
  std::size_t base = 0;
  for (std::size_t o = 0; o < boundaries_.size(); ++o) {
    const BoundaryObject& b = *boundaries_[o];
    const Affine3f t = b.worldFromObject();
    const auto local = b.localPositions();
    const auto vol = b.volumes();
    const auto tri = b.sampleTriangles();
    tbb::parallel_for(Range(0, b.size()), [&](const Range& r) {
      for (std::size_t i = r.begin(); i != r.end(); ++i) {
        bx_[base + i] = t * local[i];
        bv_[base + i] = b.velocityAt(bx_[base + i]);
        bvol_[base + i] = vol[i];
        bObject_[base + i] = std::uint32_t(o);
        bTriangle_[base + i] = tri[i];
      }
    });
    base += b.size();
  }
}

void Solver::findNeighbors() {
  const auto x = fluid_.positions();
  fluidGrid_.build(x, support_);
  // The squared pair distances land in the gradient arrays; computeDensities turns them
  // into gradient factors in place.
  fluidGrid_.query(x, support_, ff_, /*excludeSelf=*/true, &ffGradScale_);
  boundaryGrid_.query(x, support_, fb_, /*excludeSelf=*/false, &fbGradScale_);
}

void Solver::computeDensities() {
  const std::size_t n = fluid_.size();
  ratio_.resize(n);
  vol_.resize(n);
  const auto m = fluid_.masses();
  const float invRho0 = float(1.0 / settings_.rest_density);
  tbb::parallel_for(Range(0, n), [&](const Range& r) {
    for (std::size_t i = r.begin(); i != r.end(); ++i) vol_[i] = m[i] * invRho0;
  });
  const auto rho = fluid_.densities();
  const float rho0 = float(settings_.rest_density), w0 = kernel_.W0();
  // Kernel values and the density sum in one pass over the pairs, from the squared
  // distances the neighbour search left in the gradient arrays (the same bits as
  // recomputing them from the positions, without reading x_j again). W is summed from a
  // row buffer and not kept: 4 bytes per pair, 15 % of the solver's memory (PairData).
  auto densitySum = [this](std::span<float> d2ThenGradScale, std::span<const std::uint32_t> j,
                           std::span<const float> volumes) {
    constexpr std::size_t kBlock = 64;
    float w[kBlock];
    float s = 0.f;
    for (std::size_t o = 0; o < j.size(); o += kBlock) {
      const std::size_t m = std::min(kBlock, j.size() - o);
      kernel_.evalSquared(d2ThenGradScale.data() + o, w, d2ThenGradScale.data() + o, m);
      for (std::size_t k = 0; k < m; ++k) s += volumes[j[o + k]] * w[k];
    }
    return s;
  };
  tbb::parallel_for(Range(0, n), [&](const Range& r) {
    for (std::size_t i = r.begin(); i != r.end(); ++i) {
      float s = vol_[i] * w0;
      {
        const std::uint32_t b = ff_.offsets[i], e = ff_.offsets[i + 1];
        s += densitySum(std::span(ffGradScale_).subspan(b, e - b), ff_.of(i), vol_);
      }
      {
        const std::uint32_t b = fb_.offsets[i], e = fb_.offsets[i + 1];
        s += densitySum(std::span(fbGradScale_).subspan(b, e - b), fb_.of(i), bvol_);
      }
      for (std::uint32_t k = wallOffsets_[i]; k < wallOffsets_[i + 1]; ++k) s += walls_[k].density;
      ratio_[i] = s;
      rho[i] = s * rho0;
    }
  });
}

StepContext Solver::context() {
  StepContext c;
  c.settings = &settings_;
  c.restDensity = float(settings_.rest_density);
  c.positions = fluid_.positions();
  c.velocities = fluid_.velocities();
  c.volumes = vol_;
  c.densityRatios = ratio_;
  c.pressures = fluid_.pressures();
  c.kernel = &kernel_;
  c.fluid = {&ff_, ffGradScale_, fluid_.positions()};
  c.boundary = {&fb_, fbGradScale_, bx_};
  c.boundaryVolumes = bvol_;
  c.boundaryVelocities = bv_;
  c.wallOffsets = wallOffsets_;
  c.walls = walls_;
  c.stats = &stats_;
  return c;
}

void Solver::fail(const std::string& what, std::size_t i) const {
  std::ostringstream os;
  os.precision(9);
  os << "SPH solver stopped at t = " << time_ << " s, step " << steps_ << ": " << what;
  if (i < fluid_.size()) {
    const Vec3f x = fluid_.positions()[i], v = fluid_.velocities()[i];
    os << " (particle id " << fluid_.ids()[i] << ", x = (" << x.x() << ", " << x.y() << ", "
       << x.z() << "), v = (" << v.x() << ", " << v.y() << ", " << v.z() << "))";
  }
  throw RuntimeFailure(os.str());
}

void Solver::checkFinite(const char* when) const {
  const auto x = fluid_.positions();
  const auto v = fluid_.velocities();
  const auto p = fluid_.pressures();
  const std::size_t bad = firstWhere(fluid_.size(), [&](std::size_t i) {
    return !x[i].allFinite() || !v[i].allFinite() || !std::isfinite(p[i]);
  });
  if (bad != kNone) fail(std::string("non-finite position, velocity or pressure ") + when, bad);
}

double Solver::chooseTimeStep(double limit, double remaining) {
  const auto v = fluid_.velocities();
  const auto a = fluid_.accelerations();
  const float dtPrev = float(lastDt_);
  struct Best {
    float speed2 = 0.f;
    std::size_t index = kNone;
  };
  const Best best = tbb::parallel_reduce(
      Range(0, fluid_.size()), Best{},
      [&](const Range& r, Best b) {
        for (std::size_t i = r.begin(); i != r.end(); ++i) {
          const float s = (v[i] + dtPrev * a[i]).squaredNorm();
          if (s > b.speed2 || (s == b.speed2 && i < b.index)) b = {s, i};
        }
        return b;
      },
      [](const Best& x, const Best& y) {
        return (x.speed2 > y.speed2 || (x.speed2 == y.speed2 && x.index < y.index)) ? x : y;
      });
  float boundarySpeed2 = 0.f;
  for (const Vec3f& bv : bv_) boundarySpeed2 = std::max(boundarySpeed2, bv.squaredNorm());
  if (wallIntegrals_) {
    // Meshes without particles: the fastest vertex of each moving one.
    for (const auto& b : boundaries_) {
      if (!b->isMoving()) continue;
      for (const Vec3f& p : b->mesh().vertices)
        boundarySpeed2 =
            std::max(boundarySpeed2, b->velocityAt(b->worldFromObject() * p).squaredNorm());
    }
  }
  const double vmax = std::sqrt(double(std::max(best.speed2, boundarySpeed2)));
  stats_.maxSpeedMetresPerSecond = vmax;
  double dt = settings_.max_time_step_seconds;
  if (vmax > 0) dt = std::min(dt, settings_.cfl_factor * 0.4 * 2.0 * radius_ / vmax);
  // lastDt_ of the first step is the free-fall estimate (see initialTimeStep).
  if (steps_ > 0)
    dt = std::min(dt, settings_.max_time_step_growth * lastFreeDt_);
  else
    dt = std::min(dt, lastDt_);
  const StepContext ctx = context();
  dt = std::min(dt, pressure_->maxTimeStepSeconds(ctx));
  for (const auto& f : forces_) dt = std::min(dt, f->maxTimeStepSeconds(ctx));
  if (dt < settings_.min_time_step_seconds) {
    std::ostringstream os;
    os << "CFL time step " << dt << " s is below min_time_step_seconds "
       << settings_.min_time_step_seconds << " (max speed " << vmax << " m/s)";
    fail(os.str(), best.index);
  }
  lastFreeDt_ = dt;
  // advance(): a CFL step just short of the remaining time would leave a sliver step,
  // whose constant-density solve corrects the whole density error within that sliver
  // (velocity change ~ error / dt: hundreds of m/s for dt ~ 1e-7 s). Less than two CFL
  // steps left: half of it now (the other half follows).
  if (dt < remaining && remaining < 2.0 * dt) dt = 0.5 * remaining;
  return std::min(dt, limit);
}

void Solver::advanceKinematicBoundaries(double dt) {
  for (auto& b : boundaries_) {
    if (b->linearVelocity().isZero() && b->angularVelocity().isZero()) continue;
    Affine3f t = b->worldFromObject();
    const Vec3f w = b->angularVelocity();
    const float angle = w.norm() * float(dt);
    if (angle > 0.f) t.linear() = Eigen::AngleAxisf(angle, w.normalized()) * t.linear();
    t.translation() += b->linearVelocity() * float(dt);
    b->setMotion(t, b->linearVelocity(), w);
    boundaryPlaced_ = false;  // placed by the next step, which starts from this pose
  }
}

double Solver::initialTimeStep() const {
  // The fastest a resting fluid gets is free fall over its own height: a CFL step for
  // that speed, instead of max_time_step_seconds, for a first step whose pressure solve
  // still has to settle the initial lattice.
  const Vec3f g = settings_.gravity.cast<float>();
  const float gNorm = g.norm();
  const auto x = fluid_.positions();
  double dt = settings_.max_time_step_seconds;
  if (gNorm > 0.f && !x.empty()) {
    const Vec3f up = -g / gNorm;
    float lo = std::numeric_limits<float>::max(), hi = std::numeric_limits<float>::lowest();
    for (const Vec3f& p : x) {
      const float h = p.dot(up);
      lo = std::min(lo, h);
      hi = std::max(hi, h);
    }
    const double height = double(hi - lo) + 2.0 * radius_;
    const double speed = std::sqrt(2.0 * gNorm * height);
    dt = std::min(dt, settings_.cfl_factor * 0.4 * 2.0 * radius_ / speed);
  }
  return std::max(dt, settings_.min_time_step_seconds);
}

void Solver::capPressureVelocityChange(std::span<const Vec3f> before, double dt) {
  const auto v = fluid_.velocities();
  const float cap = float(settings_.max_pressure_displacement_factor * 2.0 * radius_ / dt);
  stats_.cappedParticles = tbb::parallel_reduce(
      Range(0, fluid_.size()), std::size_t(0),
      [&](const Range& r, std::size_t count) {
        for (std::size_t i = r.begin(); i != r.end(); ++i) {
          const Vec3f dv = v[i] - before[i];
          const float n = dv.norm();
          if (n <= cap) continue;
          v[i] = before[i] + (cap / n) * dv;
          ++count;
        }
        return count;
      },
      [](std::size_t a, std::size_t b) { return a + b; });
}

double Solver::step() {
  return stepLimited(std::numeric_limits<double>::infinity(),
                     std::numeric_limits<double>::infinity());
}

double Solver::stepLimited(double limit, double remaining) {
  checkFinite("at the start of the step");
  stats_ = StepStats{};
  stats_.step = steps_;
  if (steps_ % std::uint64_t(settings_.sort_interval) == 0 && !fluid_.empty()) {
    const std::vector<std::uint32_t> map = fluid_.sortMorton(support_);
    pressure_->remap(map);
  }
  updateBoundaryParticles();
  findNeighbors();
  findWalls();
  computeDensities();
  if (steps_ == 0) lastDt_ = initialTimeStep();
  StepContext ctx = context();
  {
    const auto v0 = fluid_.velocities();
    xOld_.assign(v0.begin(), v0.end());  // velocities before the divergence solve
  }
  pressure_->beginStep(ctx, lastDt_);
  capPressureVelocityChange(xOld_, lastDt_);
  const std::size_t cappedInDivergence = stats_.cappedParticles;

  const auto a = fluid_.accelerations();
  const Vec3f g = settings_.gravity.cast<float>();
  std::fill(a.begin(), a.end(), g);
  for (const auto& f : forces_) f->addAccelerations(ctx, lastDt_, a);

  const double dt = chooseTimeStep(limit, remaining);
  const float fdt = float(dt);
  const auto v = fluid_.velocities();
  tbb::parallel_for(Range(0, fluid_.size()), [&](const Range& r) {
    for (std::size_t i = r.begin(); i != r.end(); ++i) v[i] += fdt * a[i];
  });
  // xOld_ holds the velocities before the pressure solve first, then the positions.
  xOld_.assign(v.begin(), v.end());
  pressure_->solve(ctx, dt);
  capPressureVelocityChange(xOld_, dt);
  stats_.cappedParticles += cappedInDivergence;

  const auto x = fluid_.positions();
  xOld_.assign(x.begin(), x.end());
  tbb::parallel_for(Range(0, fluid_.size()), [&](const Range& r) {
    for (std::size_t i = r.begin(); i != r.end(); ++i) x[i] += fdt * v[i];
  });
  correctBoundaryPenetration();
  advanceKinematicBoundaries(dt);
  checkFinite("after the step");

  time_ += dt;
  ++steps_;
  lastDt_ = dt;
  stats_.timeStepSeconds = dt;
  for (const auto& cb : callbacks_) cb(*this);
  return dt;
}

std::size_t Solver::advance(double seconds) {
  if (!(seconds >= 0) || !std::isfinite(seconds))
    throw ConfigError("advance: seconds must be finite and >= 0, got " + std::to_string(seconds));
  const double target = time_ + seconds;
  std::size_t count = 0;
  // Remainders far below the float resolution of time are not worth a step.
  while (target - time_ > 1e-12 * std::max(1.0, target)) {
    const double remaining = target - time_;
    // Splitting a remainder between one and two nominal steps avoids a sliver step.
    const double nominal = std::min(settings_.max_time_step_seconds, lastDt_ * 1.5);
    const double limit = remaining <= nominal      ? remaining
                         : remaining < 2 * nominal ? 0.5 * remaining
                                                   : std::numeric_limits<double>::infinity();
    const double dt = stepLimited(limit, remaining);
    ++count;
    if (dt >= remaining) time_ = target;  // exact end time despite rounding
  }
  time_ = target;
  return count;
}

Solver::MemoryUsage Solver::memoryUsage() const {
  MemoryUsage m;
  m.fluidBytes = fluid_.memoryBytes() + pressure_->memoryBytes() +
                 (ratio_.capacity() + vol_.capacity()) * sizeof(float) +
                 xOld_.capacity() * sizeof(Vec3f) + fluidGrid_.memoryBytes();
  m.boundaryBytes = (bx_.capacity() + bv_.capacity()) * sizeof(Vec3f) +
                    (bvol_.capacity() + bObject_.capacity() + bTriangle_.capacity()) * 4 +
                    boundaryGrid_.memoryBytes();
  for (const auto& b : boundaries_) m.boundaryBytes += b->size() * (sizeof(Vec3f) + sizeof(float));
  m.boundaryBytes +=
      wallOffsets_.capacity() * sizeof(std::uint32_t) + walls_.capacity() * sizeof(WallContact);
  m.neighborBytes = ff_.memoryBytes() + fb_.memoryBytes() +
                    (ffGradScale_.capacity() + fbGradScale_.capacity()) * sizeof(float);
  return m;
}

}  // namespace il::sph
