#include "il/scenes/driver_registry.h"

#include <algorithm>

#include "il/core/error.h"

namespace il::scenes {

const std::vector<std::string>& DriverRegistry::builtinTypes() {
  static const std::vector<std::string> kTypes{"rigid", "replay", "sph", "skinned"};
  return kTypes;
}

DriverRegistry& DriverRegistry::add(const std::string& type, DriverReader reader) {
  if (type.empty()) throw ConfigError("driver registry: a driver type needs a name");
  const auto& builtin = builtinTypes();
  if (std::find(builtin.begin(), builtin.end(), type) != builtin.end()) {
    throw ConfigError("driver registry: '" + type + "' is a built-in driver type");
  }
  if (!reader) throw ConfigError("driver registry: '" + type + "' has no reader");
  if (!custom_.emplace(type, std::move(reader)).second) {
    throw ConfigError("driver registry: '" + type + "' is already registered");
  }
  return *this;
}

bool DriverRegistry::has(std::string_view type) const {
  const auto& builtin = builtinTypes();
  return custom_.count(type) > 0 ||
         std::find(builtin.begin(), builtin.end(), type) != builtin.end();
}

const DriverReader* DriverRegistry::find(std::string_view type) const {
  const auto it = custom_.find(type);
  return it == custom_.end() ? nullptr : &it->second;
}

std::vector<std::string> DriverRegistry::types() const {
  std::vector<std::string> out = builtinTypes();
  for (const auto& [name, reader] : custom_) out.push_back(name);
  return out;
}

}  // namespace il::scenes
