#include "il/sph/sink.h"

#include <cmath>
#include <sstream>

#include "il/core/error.h"
#include "il/sph/solver.h"

namespace il::sph {

void RegionBox::validate(const std::string& path) const {
  if (!min.allFinite()) throw ConfigError(path + "/min: must be finite");
  if (!max.allFinite()) throw ConfigError(path + "/max: must be finite");
  if (!(min.array() < max.array()).all()) {
    std::ostringstream os;
    os << path << "/max: must exceed min on every axis, got min (" << min.transpose()
       << ") and max (" << max.transpose() << ")";
    throw ConfigError(os.str());
  }
}

ParticleSinks::ParticleSinks(std::vector<RegionBox> sinks, std::optional<RegionBox> killBox) {
  for (const RegionBox& b : sinks) sinks_.push_back(b.aabb());
  if (killBox) killBox_ = killBox->aabb();
}

void ParticleSinks::restrictKillBox(const Aabb& box) {
  killBox_ = killBox_ ? killBox_->intersection(box) : box;
}

void ParticleSinks::setDeathTime(ParticleId id, double deathSeconds) {
  if (id >= deathSeconds_.size()) {
    deathSeconds_.resize(std::max<std::size_t>(id + 1, 2 * deathSeconds_.size()),
                         std::numeric_limits<double>::infinity());
  }
  if (std::isinf(deathSeconds_[id]) && std::isfinite(deathSeconds)) ++mortal_;
  deathSeconds_[id] = deathSeconds;
}

std::size_t ParticleSinks::apply(Solver& solver) {
  if (sinks_.empty() && !killBox_ && mortal_ == 0) return 0;
  const auto x = solver.positions();
  const auto ids = solver.ids();
  const double t = solver.timeSeconds();
  keep_.assign(x.size(), 1);
  std::size_t removed = 0;
  // Serial on purpose: the scan is a few ns per particle against microseconds of SPH work,
  // and counting by cause in one pass keeps the balance exact.
  for (std::size_t i = 0; i < x.size(); ++i) {
    const ParticleId id = ids[i];
    if (id < deathSeconds_.size() && deathSeconds_[id] <= t) {
      ++counts_.lifetime;
      --mortal_;
    } else if (killBox_ && !killBox_->contains(x[i])) {
      ++counts_.killBox;
    } else {
      bool inSink = false;
      for (const Aabb& s : sinks_) inSink = inSink || s.contains(x[i]);
      if (!inSink) continue;
      ++counts_.sink;
    }
    if (id < deathSeconds_.size() && std::isfinite(deathSeconds_[id])) {
      if (deathSeconds_[id] > t) --mortal_;
      deathSeconds_[id] = -std::numeric_limits<double>::infinity();  // dead, never counted again
    }
    keep_[i] = 0;
    ++removed;
  }
  if (removed > 0) solver.removeParticles(keep_);
  return removed;
}

}  // namespace il::sph
