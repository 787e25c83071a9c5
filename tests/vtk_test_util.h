#pragma once
// Reading back the legacy binary VTK files the project writes, decoded here independently of
// the writer (big-endian floats, byte by byte): what a test checks a frame or a grid against.

#include <bit>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "il/core/atomic_file.h"
#include "il/core/types.h"

namespace il::testing {

/// The 3-component array that follows the line starting with `header` (e.g. "POINTS " or
/// "velocity 3 "), whose next number is the tuple count; empty when there is no such line.
inline std::vector<Vec3f> vtkVectors(const std::filesystem::path& path, const std::string& header) {
  const std::string bytes = readFile(path);
  const std::size_t at = bytes.find("\n" + header);
  if (at == std::string::npos) return {};
  const std::size_t n = std::stoul(bytes.substr(at + 1 + header.size()));
  std::size_t pos = bytes.find('\n', at + 1) + 1;
  std::vector<Vec3f> out(n);
  for (std::size_t i = 0; i < n; ++i) {
    for (int axis = 0; axis < 3; ++axis, pos += 4) {
      std::uint32_t word = 0;
      for (int b = 0; b < 4; ++b) word = (word << 8) | static_cast<unsigned char>(bytes[pos + b]);
      out[i][axis] = std::bit_cast<float>(word);
    }
  }
  return out;
}

/// The POINTS of a legacy VTK file.
inline std::vector<Vec3f> vtkPoints(const std::filesystem::path& path) {
  return vtkVectors(path, "POINTS ");
}

}  // namespace il::testing
