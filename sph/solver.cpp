#include "sph/solver.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_reduce.h>

#include "core/error.h"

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
      volume_(latticeVolume(kernel_, 2.f * radius_)) {
  mass_ = float(settings_.rest_density) * volume_;
  pressure_ = registry.create(settings_.pressure_solver, settings_);
  if (settings_.viscosity > 0)
    forces_.push_back(std::make_shared<ViscosityXSPH>(settings_.viscosity));
  lastDt_ = settings_.max_time_step_seconds;
}

Solver::~Solver() = default;

std::size_t Solver::addFluidBlock(const Aabb& box, const Vec3f& velocity) {
  if (box.isEmpty() || !box.min().allFinite() || !box.max().allFinite())
    throw ConfigError("addFluidBlock: the box is empty or not finite");
  const float d = 2.f * radius_;
  // A particle occupies a cube of side 2r; a small slack keeps exact fits (1 m / 2r).
  const Eigen::Vector3i n = ((box.sizes().array() + 1e-4f * d) / d).floor().cast<int>();
  if ((n.array() <= 0).any()) return 0;
  const std::size_t count = std::size_t(n.x()) * n.y() * n.z();
  fluid_.reserve(fluid_.size() + count);
  for (int z = 0; z < n.z(); ++z)
    for (int y = 0; y < n.y(); ++y)
      for (int x = 0; x < n.x(); ++x)
        addParticle(box.min() + Vec3f(radius_ + x * d, radius_ + y * d, radius_ + z * d), velocity);
  return count;
}

ParticleId Solver::addParticle(const Vec3f& position, const Vec3f& velocity) {
  return fluid_.add(position, velocity, mass_);
}

void Solver::removeParticles(std::span<const std::uint8_t> keep) {
  const std::vector<std::uint32_t> map = fluid_.compact(keep);
  pressure_->remap(map);
}

std::size_t Solver::addBoundary(const TriangleMesh& mesh, const std::string& name) {
  // 1.5 r as SPlisHSPlasH's regular triangle sampling: finer than the fluid spacing 2r, so
  // that the boundary density has no holes a particle could slip through between samples.
  boundaries_.push_back(std::make_unique<BoundaryObject>(name, mesh, 1.5f * radius_, kernel_));
  boundaryDirty_ = true;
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
  boundaryDirty_ = true;
}

void Solver::addForce(std::shared_ptr<NonPressureForce> force) {
  if (force) forces_.push_back(std::move(force));
}

void Solver::addStepCallback(StepCallback callback) {
  if (callback) callbacks_.push_back(std::move(callback));
}

void Solver::updateBoundaryParticles() {
  if (!boundaryDirty_) return;
  std::size_t total = 0;
  for (const auto& b : boundaries_) total += b->size();
  bx_.resize(total);
  bv_.resize(total);
  bvol_.resize(total);
  bObject_.resize(total);
  std::size_t base = 0;
  for (std::size_t o = 0; o < boundaries_.size(); ++o) {
    const BoundaryObject& b = *boundaries_[o];
    const Affine3f t = b.worldFromObject();
    const auto local = b.localPositions();
    const auto vol = b.volumes();
    tbb::parallel_for(Range(0, b.size()), [&](const Range& r) {
      for (std::size_t i = r.begin(); i != r.end(); ++i) {
        bx_[base + i] = t * local[i];
        bv_[base + i] = b.velocityAt(bx_[base + i]);
        bvol_[base + i] = vol[i];
        bObject_[base + i] = std::uint32_t(o);
      }
    });
    base += b.size();
  }
  boundaryGrid_.build(bx_, support_);
  boundaryDirty_ = false;
}

void Solver::findNeighbors() {
  const auto x = fluid_.positions();
  fluidGrid_.build(x, support_);
  fluidGrid_.query(x, support_, ff_, /*excludeSelf=*/true);
  boundaryGrid_.query(x, support_, fb_, /*excludeSelf=*/false);
  ffW_.resize(ff_.pairCount());
  ffGradW_.resize(ff_.pairCount());
  fbW_.resize(fb_.pairCount());
  fbGradW_.resize(fb_.pairCount());
  tbb::parallel_for(Range(0, x.size()), [&](const Range& r) {
    for (std::size_t i = r.begin(); i != r.end(); ++i) {
      const Vec3f xi = x[i];
      for (std::uint32_t k = ff_.offsets[i]; k < ff_.offsets[i + 1]; ++k) {
        const Vec3f d = xi - x[ff_.indices[k]];
        ffW_[k] = kernel_.W(d.norm());
        ffGradW_[k] = kernel_.gradW(d);
      }
      for (std::uint32_t k = fb_.offsets[i]; k < fb_.offsets[i + 1]; ++k) {
        const Vec3f d = xi - bx_[fb_.indices[k]];
        fbW_[k] = kernel_.W(d.norm());
        fbGradW_[k] = kernel_.gradW(d);
      }
    }
  });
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
  tbb::parallel_for(Range(0, n), [&](const Range& r) {
    for (std::size_t i = r.begin(); i != r.end(); ++i) {
      float s = vol_[i] * w0;
      for (std::uint32_t k = ff_.offsets[i]; k < ff_.offsets[i + 1]; ++k)
        s += vol_[ff_.indices[k]] * ffW_[k];
      for (std::uint32_t k = fb_.offsets[i]; k < fb_.offsets[i + 1]; ++k)
        s += bvol_[fb_.indices[k]] * fbW_[k];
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
  c.fluid = {&ff_, ffW_, ffGradW_};
  c.boundary = {&fb_, fbW_, fbGradW_};
  c.boundaryVolumes = bvol_;
  c.boundaryVelocities = bv_;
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

double Solver::chooseTimeStep(double limit) {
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
  const double vmax = std::sqrt(double(std::max(best.speed2, boundarySpeed2)));
  stats_.maxSpeedMetresPerSecond = vmax;
  double dt = settings_.max_time_step_seconds;
  if (vmax > 0) dt = std::min(dt, settings_.cfl_factor * 0.4 * 2.0 * radius_ / vmax);
  dt = std::min(dt, pressure_->maxTimeStepSeconds(context()));
  if (dt < settings_.min_time_step_seconds) {
    std::ostringstream os;
    os << "CFL time step " << dt << " s is below min_time_step_seconds "
       << settings_.min_time_step_seconds << " (max speed " << vmax << " m/s)";
    fail(os.str(), best.index);
  }
  return std::min(dt, limit);
}

void Solver::correctBoundaryPenetration() {
  if (!settings_.boundary_correction || boundaries_.empty()) {
    stats_.correctedParticles = 0;
    return;
  }
  const auto x = fluid_.positions();
  const auto v = fluid_.velocities();
  const float dmin = float(settings_.boundary_min_distance_factor) * radius_;
  const std::size_t corrected = tbb::parallel_reduce(
      Range(0, fluid_.size()), std::size_t(0),
      [&](const Range& r, std::size_t count) {
        for (std::size_t i = r.begin(); i != r.end(); ++i) {
          if (fb_.count(i) == 0) continue;  // far from every wall at the step's start
          // The few objects this particle's boundary neighbours belong to.
          std::uint32_t objs[8];
          int nObj = 0;
          for (std::uint32_t b : fb_.of(i)) {
            const std::uint32_t o = bObject_[b];
            if (std::find(objs, objs + nObj, o) == objs + nObj && nObj < 8) objs[nObj++] = o;
          }
          bool moved = false;
          for (int oi = 0; oi < nObj; ++oi) {
            const BoundaryObject& obj = *boundaries_[objs[oi]];
            const Affine3f& worldFromObject = obj.worldFromObject();
            const Affine3f objectFromWorld = worldFromObject.inverse(Eigen::Isometry);
            const Vec3f xn = objectFromWorld * x[i], xo = objectFromWorld * xOld_[i];
            const SurfacePoint q = obj.surface().closest(xn);
            if (q.distance > support_) continue;
            const Vec3f nt = obj.mesh().faceNormal(q.triangle);
            const float sNew = (xn - q.point).dot(nt), sOld = (xo - q.point).dot(nt);
            // The closest point is the plane projection only inside the triangle; at its
            // edges the plane test says nothing about crossing.
            const bool inside = std::abs(std::abs(sNew) - q.distance) <= 1e-4f * support_;
            Vec3f push;
            if (inside && sOld * sNew < 0.f) {
              push = sOld > 0.f ? nt : Vec3f(-nt);
            } else if (q.distance < dmin) {
              push = q.distance > 1e-7f ? Vec3f((xn - q.point) / q.distance)
                                        : (sOld >= 0.f ? nt : Vec3f(-nt));
            } else {
              continue;
            }
            x[i] = worldFromObject * (q.point + dmin * push);
            const Vec3f nWorld = (worldFromObject.linear() * push).normalized();
            const float vn = (v[i] - obj.velocityAt(x[i])).dot(nWorld);
            if (vn < 0.f) v[i] -= vn * nWorld;
            moved = true;
          }
          count += moved ? 1 : 0;
        }
        return count;
      },
      [](std::size_t a, std::size_t b) { return a + b; });
  stats_.correctedParticles = corrected;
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
    boundaryDirty_ = true;
  }
}

double Solver::step() {
  return stepLimited(std::numeric_limits<double>::infinity());
}

double Solver::stepLimited(double limit) {
  checkFinite("at the start of the step");
  stats_ = StepStats{};
  stats_.step = steps_;
  if (steps_ % std::uint64_t(settings_.sort_interval) == 0 && !fluid_.empty()) {
    const std::vector<std::uint32_t> map = fluid_.sortMorton(support_);
    pressure_->remap(map);
  }
  updateBoundaryParticles();
  findNeighbors();
  computeDensities();
  StepContext ctx = context();
  pressure_->beginStep(ctx, lastDt_);

  const auto a = fluid_.accelerations();
  const Vec3f g = settings_.gravity.cast<float>();
  std::fill(a.begin(), a.end(), g);
  for (const auto& f : forces_) f->addAccelerations(ctx, lastDt_, a);

  const double dt = chooseTimeStep(limit);
  const float fdt = float(dt);
  const auto v = fluid_.velocities();
  tbb::parallel_for(Range(0, fluid_.size()), [&](const Range& r) {
    for (std::size_t i = r.begin(); i != r.end(); ++i) v[i] += fdt * a[i];
  });
  pressure_->solve(ctx, dt);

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
    const double dt = stepLimited(limit);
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
                    (bvol_.capacity() + bObject_.capacity()) * 4 + boundaryGrid_.memoryBytes();
  for (const auto& b : boundaries_) m.boundaryBytes += b->size() * (sizeof(Vec3f) + sizeof(float));
  m.neighborBytes = ff_.memoryBytes() + fb_.memoryBytes() +
                    (ffW_.capacity() + fbW_.capacity()) * sizeof(float) +
                    (ffGradW_.capacity() + fbGradW_.capacity()) * sizeof(Vec3f);
  return m;
}

}  // namespace il::sph
