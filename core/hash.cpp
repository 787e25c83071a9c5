#include "il/core/hash.h"

#include <array>
#include <fstream>

#include "il/core/error.h"

namespace il {

namespace {
constexpr std::uint64_t kFnvPrime = 0x100000001b3ull;
}

Hasher& Hasher::update(const void* data, std::size_t bytes) {
  const auto* p = static_cast<const unsigned char*>(data);
  std::uint64_t h = state_;
  for (std::size_t i = 0; i < bytes; ++i) {
    h ^= p[i];
    h *= kFnvPrime;
  }
  state_ = h;
  return *this;
}

Hasher& Hasher::updateFile(const std::filesystem::path& path) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) throw IoError(path.string() + ": no such file");
  if (std::filesystem::is_directory(path, ec)) throw IoError(path.string() + ": is a folder");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw IoError(path.string() + ": cannot open for hashing");
  // Chunked so that hashing a large mesh or trajectory file does not load it whole.
  std::array<char, 1 << 16> chunk{};
  while (in) {
    in.read(chunk.data(), chunk.size());
    const std::streamsize got = in.gcount();
    if (got > 0) update(chunk.data(), static_cast<std::size_t>(got));
  }
  if (in.bad()) throw IoError(path.string() + ": read failed while hashing");
  return *this;
}

std::string Hasher::hex() const {
  static constexpr char kDigits[] = "0123456789abcdef";
  std::string out(16, '0');
  std::uint64_t v = state_;
  for (int i = 15; i >= 0; --i) {
    out[static_cast<std::size_t>(i)] = kDigits[v & 0xf];
    v >>= 4;
  }
  return out;
}

}  // namespace il
