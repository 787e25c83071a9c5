#include "il/drivers/motion_driver.h"

#include <cmath>
#include <string>

#include "il/core/error.h"

namespace il::drivers {

void MotionDriver::advance(double dtSeconds) {
  if (!std::isfinite(dtSeconds) || dtSeconds <= 0.0) {
    throw ConfigError(kind() + " driver: time step must be finite and positive, got " +
                      std::to_string(dtSeconds));
  }
  onAdvance(dtSeconds);
  timeSeconds_ += dtSeconds;
}

}  // namespace il::drivers
