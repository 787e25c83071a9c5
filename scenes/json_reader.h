#pragma once
/// @file
/// @brief Strict JSON access for scene files (and custom driver types, see
/// driver_registry.h): every error names the file and JSON path,
/// and keys a reader does not consume are reported as unknown.

#include <array>
#include <cstdint>
#include <limits>
#include <set>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "il/core/error.h"

namespace il::scenes {

/// A view of one JSON object at a path; call `finish()` after reading to reject unknown keys.
class ObjectReader {
 public:
  ObjectReader(const nlohmann::json& j, std::string path, const std::string& file);

  bool has(const std::string& key) const { return j_.contains(key); }
  const std::string& path() const { return path_; }
  std::string childPath(const std::string& key) const { return path_ + "/" + key; }

  /// Reads `key` into `out` when present (keeps the default otherwise).
  template <typename T>
  void optional(const std::string& key, T& out);
  /// Reads `key`, which must be present.
  template <typename T>
  T required(const std::string& key);
  /// A nested object (must be an object when present).
  ObjectReader object(const std::string& key);
  /// The elements of an array-valued key (must be an array when present).
  std::vector<const nlohmann::json*> array(const std::string& key);
  const nlohmann::json& raw(const std::string& key);

  /// @throw ConfigError listing the first unknown key and the keys this object accepts.
  void finish() const;
  [[noreturn]] void fail(const std::string& key, const std::string& what) const;

 private:
  template <typename T>
  T convert(const std::string& key, const nlohmann::json& v) const;

  const nlohmann::json& j_;
  std::string path_;
  const std::string& file_;
  std::set<std::string> used_;
};

template <typename T>
T ObjectReader::convert(const std::string& key, const nlohmann::json& v) const {
  // nlohmann converts silently between numbers and accepts floats for ints; be strict so
  // that `"bins": 16.5` or `"bins": "16"` are errors rather than surprises.
  if constexpr (std::is_same_v<T, bool>) {
    if (!v.is_boolean()) fail(key, "must be true or false");
  } else if constexpr (std::is_integral_v<T>) {
    if (!v.is_number_integer()) fail(key, "must be an integer");
    if (std::is_unsigned_v<T> && v.is_number_integer() && !v.is_number_unsigned() &&
        v.get<long long>() < 0) {
      fail(key, "must not be negative");
    }
    // nlohmann holds integers as 64 bits and get<int> would truncate 2^32 + 1 to 1.
    const bool fits =
        v.is_number_unsigned()
            ? v.get<std::uint64_t>() <= std::uint64_t(std::numeric_limits<T>::max())
            : v.get<std::int64_t>() >= std::int64_t(std::numeric_limits<T>::min()) &&
                  (std::is_unsigned_v<T> ||
                   v.get<std::int64_t>() <= std::int64_t(std::numeric_limits<T>::max()));
    if (!fits) {
      fail(key, "is " + v.dump() + ", outside the range of the setting (" +
                    std::to_string(std::numeric_limits<T>::min()) + " to " +
                    std::to_string(std::numeric_limits<T>::max()) + ")");
    }
  } else if constexpr (std::is_floating_point_v<T>) {
    if (!v.is_number()) fail(key, "must be a number");
  } else if constexpr (std::is_same_v<T, std::string>) {
    if (!v.is_string()) fail(key, "must be a string");
  } else if constexpr (std::is_same_v<T, std::array<double, 3>>) {
    if (!v.is_array() || v.size() != 3 || !v[0].is_number() || !v[1].is_number() ||
        !v[2].is_number()) {
      fail(key, "must be an array of 3 numbers");
    }
  }
  return v.get<T>();
}

template <typename T>
void ObjectReader::optional(const std::string& key, T& out) {
  used_.insert(key);
  if (j_.contains(key)) out = convert<T>(key, j_.at(key));
}

template <typename T>
T ObjectReader::required(const std::string& key) {
  used_.insert(key);
  if (!j_.contains(key)) fail(key, "is required");
  return convert<T>(key, j_.at(key));
}

}  // namespace il::scenes
