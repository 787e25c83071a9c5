#include "il/sph/emitter.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <sstream>

#include "il/core/error.h"
#include "il/core/random.h"
#include "il/sph/solver.h"

namespace il::sph {
namespace {

void requireFinite(const Vec3d& v, const std::string& path, const char* field) {
  if (!v.allFinite()) throw ConfigError(path + "/" + field + ": must be finite");
}

void requireNonNegative(double v, const std::string& path, const char* field) {
  if (!std::isfinite(v) || v < 0) {
    std::ostringstream os;
    os << path << '/' << field << ": must be finite and >= 0, got " << v;
    throw ConfigError(os.str());
  }
}

}  // namespace

void EmissionTiming::validate(const std::string& path) const {
  requireNonNegative(start_seconds, path, "start_seconds");
  if (std::isnan(stop_seconds) || !(stop_seconds > start_seconds)) {
    std::ostringstream os;
    os << path << "/stop_seconds: must be greater than start_seconds (" << start_seconds
       << "), got " << stop_seconds;
    throw ConfigError(os.str());
  }
  requireNonNegative(lifetime_seconds, path, "lifetime_seconds");
}

void BoxEmitterSettings::validate(const std::string& path) const {
  requireFinite(min, path, "min");
  requireFinite(max, path, "max");
  if (!(min.array() < max.array()).all())
    throw ConfigError(path + "/max: must exceed min on every axis");
  requireFinite(velocity, path, "velocity");
  requireNonNegative(rate_per_second, path, "rate_per_second");
  requireNonNegative(volume_flow_m3_per_second, path, "volume_flow_m3_per_second");
  if (rate_per_second > 0 && volume_flow_m3_per_second > 0)
    throw ConfigError(path + "/volume_flow_m3_per_second: give rate_per_second or " +
                      "volume_flow_m3_per_second, not both");
  timing.validate(path);
}

void NozzleEmitterSettings::validate(const std::string& path) const {
  requireFinite(centre, path, "centre");
  requireFinite(direction, path, "direction");
  if (!(direction.norm() > 1e-9)) throw ConfigError(path + "/direction: must not be zero");
  if (!std::isfinite(radius_metres) || radius_metres <= 0)
    throw ConfigError(path + "/radius_metres: must be finite and > 0");
  requireNonNegative(volume_flow_m3_per_second, path, "volume_flow_m3_per_second");
  if (volume_flow_m3_per_second == 0 &&
      (!std::isfinite(speed_metres_per_second) || speed_metres_per_second <= 0))
    throw ConfigError(path + "/speed_metres_per_second: must be finite and > 0");
  timing.validate(path);
}

std::size_t Emitter::emit(Solver& solver, std::vector<ParticleId>& born) {
  const double now = solver.timeSeconds();
  if (now < timing_.start_seconds || doneUntil_ >= timing_.stop_seconds) return 0;
  const double from = std::max(doneUntil_, timing_.start_seconds);
  const double to = std::min(now, timing_.stop_seconds);
  if (to < from) return 0;
  const std::size_t before = born.size();
  onEmit(solver, from, to, now, born);
  doneUntil_ = to;
  const std::size_t count = born.size() - before;
  emitted_ += count;
  return count;
}

BoxEmitter::BoxEmitter(const BoxEmitterSettings& settings, double particleRadius)
    : Emitter(settings.timing), settings_(settings), radius_(float(particleRadius)) {
  const double d = 2 * particleRadius;
  // Same slack as Solver::addFluidBlock, so that a box emitter and a block agree.
  for (int a = 0; a < 3; ++a)
    dims_[a] = int(std::floor((settings.max[a] - settings.min[a] + 1e-4 * d) / d));
  const std::size_t n = dims_.minCoeff() > 0 ? std::size_t(dims_.prod()) : 0;
  std::vector<std::uint32_t> order(n);
  std::iota(order.begin(), order.end(), 0u);
  Rng rng(settings.seed);
  for (std::size_t i = n; i > 1; --i) std::swap(order[i - 1], order[rng.below(i)]);
  rankOf_.resize(n);
  sites_.resize(n);
  const Vec3f lo = settings.min.cast<float>();
  for (std::size_t rank = 0; rank < n; ++rank) {
    const std::uint32_t c = order[rank];
    const int x = int(c % std::uint32_t(dims_.x()));
    const int y = int((c / std::uint32_t(dims_.x())) % std::uint32_t(dims_.y()));
    const int z = int(c / std::uint32_t(dims_.x() * dims_.y()));
    rankOf_[c] = std::uint32_t(rank);
    sites_[rank] =
        lo + Vec3f(radius_ + float(x * d), radius_ + float(y * d), radius_ + float(z * d));
  }
  if (settings.rate_per_second > 0) {
    rate_ = settings.rate_per_second;
  } else if (settings.volume_flow_m3_per_second > 0) {
    rate_ = settings.volume_flow_m3_per_second / (d * d * d);
  }
}

void BoxEmitter::onEmit(Solver& solver, double from, double to, double,
                        std::vector<ParticleId>& born) {
  if (sites_.empty()) return;
  const bool refill = rate_ == 0.0;
  if (!refill) {
    budget_ += rate_ * (to - from);
    if (budget_ < 1.0) return;
  }
  // Occupancy of the lattice sites: a particle blocks the sites closer than 1.8 r.
  occupied_.assign(sites_.size(), 0);
  const float d = 2.f * radius_, block2 = (1.8f * radius_) * (1.8f * radius_);
  const Vec3f lo = settings_.min.cast<float>() + Vec3f::Constant(radius_);
  for (const Vec3f& p : solver.positions()) {
    const Vec3f g = (p - lo) / d;
    const Eigen::Vector3i c = g.array().round().cast<int>();
    for (int dz = -1; dz <= 1; ++dz)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          const Eigen::Vector3i s = c + Eigen::Vector3i(dx, dy, dz);
          if ((s.array() < 0).any() || (s.array() >= dims_.array()).any()) continue;
          const std::size_t cell =
              std::size_t(s.x()) +
              std::size_t(dims_.x()) *
                  (std::size_t(s.y()) + std::size_t(dims_.y()) * std::size_t(s.z()));
          const std::uint32_t rank = rankOf_[cell];
          if ((sites_[rank] - p).squaredNorm() < block2) occupied_[rank] = 1;
        }
  }
  const Vec3f v = settings_.velocity.cast<float>();
  for (std::size_t rank = 0; rank < sites_.size() && (refill || budget_ >= 1.0); ++rank) {
    if (occupied_[rank]) continue;
    born.push_back(solver.addParticle(sites_[rank], v));
    if (!refill) budget_ -= 1.0;
  }
  budget_ = std::min(budget_, 1.0);
}

std::vector<Vec3f> discLattice(const Vec3f& normal, float radius, float spacing) {
  // Any orthonormal basis of the plane works; this one is continuous away from normal = x.
  const Vec3f helper = std::abs(normal.x()) < 0.9f ? Vec3f::UnitX() : Vec3f::UnitY();
  const Vec3f u = normal.cross(helper).normalized(), w = normal.cross(u);
  const float reach = radius - 0.5f * spacing;
  const int n = int(std::ceil(radius / spacing));
  std::vector<Vec3f> out;
  for (int j = -n; j <= n; ++j)
    for (int i = -n; i <= n; ++i) {
      const float a = float(i) * spacing, b = float(j) * spacing;
      if ((i == 0 && j == 0) || a * a + b * b <= reach * reach) out.push_back(a * u + b * w);
    }
  return out;
}

NozzleEmitter::NozzleEmitter(const NozzleEmitterSettings& settings, double particleRadius)
    : Emitter(settings.timing),
      settings_(settings),
      direction_(settings.direction.normalized().cast<float>()),
      spacing_(2 * particleRadius),
      speed_(settings.speed_metres_per_second) {
  layer_ = discLattice(direction_, float(settings.radius_metres), float(spacing_));
  if (settings.volume_flow_m3_per_second > 0)
    speed_ = settings.volume_flow_m3_per_second / (double(layer_.size()) * spacing_ * spacing_);
}

double NozzleEmitter::particlesPerSecond() const {
  return double(layer_.size()) * speed_ / spacing_;
}

void NozzleEmitter::onEmit(Solver& solver, double, double to, double now,
                           std::vector<ParticleId>& born) {
  const double interval = spacing_ / speed_;
  const Vec3f c = settings_.centre.cast<float>(), v = float(speed_) * direction_;
  for (;;) {
    const double tk = timing().start_seconds + double(nextLayer_) * interval;
    if (tk > to || tk >= timing().stop_seconds) break;
    // Where the layer has got to since it left: keeps layers 2r apart along the jet.
    const Vec3f along = float(speed_ * (now - tk)) * direction_;
    for (const Vec3f& o : layer_) born.push_back(solver.addParticle(c + o + along, v));
    ++nextLayer_;
  }
}

}  // namespace il::sph
