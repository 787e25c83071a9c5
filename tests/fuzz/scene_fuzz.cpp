// libFuzzer target: the scene JSON reader, il::scenes::parseScene (scenes/scene.cpp).
//
// The scene is parsed as if it were <temp>/scene.json, so relative mesh and animation paths
// resolve in the target's own folder, which holds one small mesh (object.obj) for inputs
// that name it. Documents naming paths outside that folder are skipped (fuzz_util.h).
#include <cstddef>
#include <cstdint>
#include <string>

#include "fuzz_util.h"
#include "il/scenes/scene.h"

namespace {

const std::filesystem::path& sceneFolder() {
  static const std::filesystem::path dir = [] {
    const auto d = il::fuzz::tempDir();
    il::fuzz::writeBytes(
        d / "object.obj",
        "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n");
    return d;
  }();
  return dir;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  if (il::fuzz::namesOutsidePath(text)) return 0;
  const auto source = sceneFolder() / "scene.json";
  il::fuzz::expectIlErrors([&] { (void)il::scenes::parseScene(text, source); });
  return 0;
}
