#pragma once
/// @file
/// @brief Stable 64-bit content hash (FNV-1a) for scene identity.
///
/// Written by hand because none of the project's libraries offers a hash whose value is
/// specified across versions and platforms (std::hash and boost::hash are not). FNV-1a is
/// not cryptographic; it identifies inputs, it does not authenticate them.

#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>

namespace il {

class Hasher {
 public:
  Hasher& update(const void* data, std::size_t bytes);
  Hasher& update(std::string_view text) { return update(text.data(), text.size()); }
  /// Hashes a file's bytes. @throw IoError naming the file when it cannot be read.
  Hasher& updateFile(const std::filesystem::path& path);
  std::uint64_t value() const { return state_; }
  /// 16 lowercase hex digits.
  std::string hex() const;

 private:
  std::uint64_t state_ = 0xcbf29ce484222325ull;
};

}  // namespace il
