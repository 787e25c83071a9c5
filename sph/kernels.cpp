#include "il/sph/kernels.h"

#include "il/core/error.h"

namespace il::sph {

bool Kernel::isKnown(std::string_view name) {
  return name == "cubic_spline" || name == "wendland_c2";
}

Kernel::Kernel(std::string_view name, float supportRadiusMetres, const std::string& path)
    : type_(Type::CubicSpline), cubic_(supportRadiusMetres), wendland_(supportRadiusMetres) {
  if (name == "cubic_spline") {
    type_ = Type::CubicSpline;
  } else if (name == "wendland_c2") {
    type_ = Type::WendlandC2;
  } else {
    throw ConfigError(path + ": unknown kernel '" + std::string(name) +
                      "' (known: cubic_spline, wendland_c2)");
  }
  if (!(supportRadiusMetres > 0.f) || !std::isfinite(supportRadiusMetres))
    throw ConfigError(path + ": support radius must be positive and finite");
}

}  // namespace il::sph
