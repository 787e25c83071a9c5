#pragma once
/// @file
/// @brief Typed exceptions thrown by setup and I/O code. Hot loops never throw.
///
/// Messages are one line and name the offending file, JSON path or value, so the CLI can
/// print `what()` as is.

#include <stdexcept>
#include <string>

namespace il {

/// Base of every exception the library throws on purpose.
class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// A parameter, scene file or argument is invalid (names the JSON path or field).
class ConfigError : public Error {
 public:
  using Error::Error;
};

/// A file cannot be read, written or parsed (names the file).
class IoError : public Error {
 public:
  using Error::Error;
};

/// Input data is unusable: empty mesh, NaN coordinate, inconsistent particle arrays.
class DataError : public Error {
 public:
  using Error::Error;
};

/// Two results cannot be compared (different settings); names the setting that differs.
class IncompatibleError : public Error {
 public:
  using Error::Error;
};

/// A simulation or capture stopped because it became invalid (NaN, memory bound reached).
class RuntimeFailure : public Error {
 public:
  using Error::Error;
};

}  // namespace il
