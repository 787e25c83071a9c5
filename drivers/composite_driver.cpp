#include "il/drivers/composite_driver.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <string>
#include <utility>

#include "il/core/error.h"

namespace il::drivers {

namespace {

std::string childName(std::size_t index, const MotionDriver& child) {
  return "composite driver child " + std::to_string(index) + " (" + child.kind() + ")";
}

}  // namespace

void CompositeDriver::add(std::unique_ptr<MotionDriver> child) {
  if (!child) throw ConfigError("composite driver: cannot add a null child");
  const std::size_t index = children_.size();
  if (index >= kMaxChildren) {
    throw ConfigError("composite driver: cannot add more than " + std::to_string(kMaxChildren) +
                      " children");
  }
  if (child->timeSeconds() != timeSeconds()) {
    throw ConfigError(childName(index, *child) + ": its clock is at " +
                      std::to_string(child->timeSeconds()) + " s but the composite's is at " +
                      std::to_string(timeSeconds()) + " s");
  }
  // Checked before taking ownership so that a rejected child leaves the composite as it was.
  checkChild(index, *child, timeSeconds());
  children_.push_back(std::move(child));
  gather();
}

bool CompositeDriver::finished() const {
  return std::all_of(children_.begin(), children_.end(),
                     [](const auto& child) { return child->finished(); });
}

void CompositeDriver::onAdvance(double dtSeconds) {
  for (auto& child : children_) child->advance(dtSeconds);
  const double now = timeSeconds() + dtSeconds;
  for (std::size_t k = 0; k < children_.size(); ++k) checkChild(k, *children_[k], now);
  gather();
}

void CompositeDriver::checkChild(std::size_t index, const MotionDriver& child,
                                 double timeSeconds) const {
  const ParticleView view = child.particles();
  if (!view.consistent()) {
    throw RuntimeFailure(childName(index, child) + " at " + std::to_string(timeSeconds) +
                         " s: particle arrays differ in length");
  }
  const auto tooLarge = std::find_if(view.ids.begin(), view.ids.end(),
                                     [](ParticleId id) { return (id >> kChildIdBits) != 0; });
  if (tooLarge != view.ids.end()) {
    throw RuntimeFailure(childName(index, child) + " at " + std::to_string(timeSeconds) +
                         " s: particle id " + std::to_string(*tooLarge) +
                         " is 2^48 or more and cannot be encoded with the child index");
  }
}

void CompositeDriver::gather() {
  std::vector<std::size_t> offsets(children_.size() + 1, 0);
  for (std::size_t k = 0; k < children_.size(); ++k) {
    offsets[k + 1] = offsets[k] + children_[k]->particles().size();
  }
  const std::size_t total = offsets.back();
  ids_.resize(total);
  positions_.resize(total);
  velocities_.resize(total);
  for (std::size_t k = 0; k < children_.size(); ++k) {
    const ParticleView view = children_[k]->particles();
    const std::size_t base = offsets[k];
    const ParticleId tag = encodeId(k, 0);
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, view.size()),
                      [&](const tbb::blocked_range<std::size_t>& range) {
                        for (std::size_t i = range.begin(); i != range.end(); ++i) {
                          ids_[base + i] = tag | view.ids[i];
                          positions_[base + i] = view.positions[i];
                          velocities_[base + i] = view.velocities[i];
                        }
                      });
  }
}

std::vector<const MotionDriver*> driversOf(const MotionDriver& root) {
  const auto* composite = dynamic_cast<const CompositeDriver*>(&root);
  if (!composite) return {&root};
  std::vector<const MotionDriver*> out;
  for (std::size_t i = 0; i < composite->size(); ++i) out.push_back(&composite->child(i));
  return out;
}

}  // namespace il::drivers
