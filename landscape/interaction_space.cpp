#include "il/landscape/interaction_space.h"

#include "il/core/error.h"

namespace il::landscape {

InteractionSpace InteractionSpace::around(const Aabb& objectBounds, float margin) {
  InteractionSpace space;
  space.box = Aabb(objectBounds.min() - Vec3f::Constant(margin),
                   objectBounds.max() + Vec3f::Constant(margin));
  return space;
}

void InteractionSpace::validate(const std::string& source) const {
  if (!box.min().allFinite() || !box.max().allFinite()) {
    throw ConfigError(source + ": interaction space bounds are not finite");
  }
  if ((box.max() - box.min()).minCoeff() <= 0.f) {
    throw ConfigError(source + ": interaction space must have positive extent in x, y and z");
  }
}

}  // namespace il::landscape
