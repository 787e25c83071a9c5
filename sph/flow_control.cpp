#include "il/sph/flow_control.h"

#include "il/sph/solver.h"

namespace il::sph {

void FlowControl::addEmitter(std::unique_ptr<Emitter> emitter) {
  if (emitter) emitters_.push_back(std::move(emitter));
}

void FlowControl::setWindTunnel(std::unique_ptr<WindTunnel> tunnel) {
  tunnel_ = std::move(tunnel);
  if (tunnel_) sinks_.restrictKillBox(tunnel_->domain());
}

void FlowControl::attach(Solver& solver) {
  initial_ = solver.particleCount();
  // The callback hands out a const Solver; the same solver is reached through the
  // reference captured here, which is the owner's (non-const) object.
  solver.addStepCallback([this, &solver](const Solver&) { apply(solver); });
}

void FlowControl::apply(Solver& solver) {
  sinks_.apply(solver);
  scratch_.clear();
  if (tunnel_) tunnel_->apply(solver, scratch_);
  const double now = solver.timeSeconds();
  for (const auto& e : emitters_) {
    const std::size_t from = scratch_.size();
    e->emit(solver, scratch_);
    if (e->timing().lifetime_seconds > 0) {
      for (std::size_t k = from; k < scratch_.size(); ++k)
        sinks_.setDeathTime(scratch_[k], now + e->timing().lifetime_seconds);
    }
  }
  emitted_ += scratch_.size();
  born_.insert(born_.end(), scratch_.begin(), scratch_.end());
}

std::vector<ParticleId> FlowControl::takeBorn() {
  std::vector<ParticleId> out;
  out.swap(born_);
  return out;
}

}  // namespace il::sph
