// libFuzzer target: the OBJ reader behind il::loadMesh (core/mesh_formats.cpp).
#include "mesh_fuzz.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return il::fuzz::fuzzMeshFile(data, size, ".obj");
}
