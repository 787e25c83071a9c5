#pragma once
/// @file
/// @brief The interaction space U: the box in which sensors observe motion.

#include <string>

#include "il/core/types.h"

namespace il::landscape {

/// @brief Fixed-size box around the observed object (paper, "Interaction Landscapes").
///
/// Sensors tile exactly this box; particles outside it are not recorded.
struct InteractionSpace {
  Aabb box;

  /// Object bounds grown by `margin` world units on every side.
  static InteractionSpace around(const Aabb& objectBounds, float margin);
  /// @throw ConfigError when the box is empty, not finite or flat in some axis.
  void validate(const std::string& source = "interaction_space") const;
};

}  // namespace il::landscape
