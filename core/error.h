#pragma once
/// @file
/// @brief Typed exceptions thrown by setup and I/O code. Hot loops never throw.
///
/// Messages are one line and name the offending file, JSON path or value, so the CLI can
/// print `what()` as is. Values in messages come from users' files, so Error makes sure of
/// it: control characters are escaped and a message longer than kMaxErrorMessageBytes is cut
/// in the middle (a 1 MB JSON string echoed back stays a readable line).

#include <cstddef>
#include <stdexcept>
#include <string>
#include <string_view>

namespace il {

inline constexpr std::size_t kMaxErrorMessageBytes = 1000;

/// @brief `text` as one printable line: control characters as \n, \t, \xNN; when longer
/// than `maxBytes`, its start and end around "[... N bytes cut ...]", cut between UTF-8
/// characters.
std::string printableMessage(std::string_view text, std::size_t maxBytes = kMaxErrorMessageBytes);

/// Base of every exception the library throws on purpose.
class Error : public std::runtime_error {
 public:
  explicit Error(const std::string& message) : std::runtime_error(printableMessage(message)) {}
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
