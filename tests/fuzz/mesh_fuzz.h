#pragma once
/// @file
/// @brief The body of the four mesh-reader targets (obj, ply, off, stl): the input is a
/// mesh file of one format, read by il::loadMesh; a mesh it accepts must survive a PLY
/// round trip (savePly, loadMesh) unchanged.

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

#include "fuzz_util.h"
#include "il/core/mesh_io.h"

namespace il::fuzz {

inline int fuzzMeshFile(const std::uint8_t* data, std::size_t size, const std::string& extension) {
  const auto input = tempDir() / ("input" + extension);
  writeBytes(input, std::string_view(reinterpret_cast<const char*>(data), size));
  TriangleMesh mesh;
  if (!expectIlErrors([&] { mesh = loadMesh(input); })) return 0;

  // A loaded mesh is valid (loadMesh validated it), so writing it must work and reading it
  // back must give the same vertices (float32 in PLY: exact) and triangles.
  const auto copy = tempDir() / "roundtrip.ply";
  TriangleMesh back;
  try {
    savePly(copy, mesh);
    back = loadMesh(copy);
  } catch (const std::exception& e) {
    fail("a mesh loadMesh accepted does not survive savePly + loadMesh: " + std::string(e.what()));
  }
  if (back.vertices != mesh.vertices || back.triangles != mesh.triangles) {
    fail("PLY round trip changed the mesh");
  }
  return 0;
}

}  // namespace il::fuzz
