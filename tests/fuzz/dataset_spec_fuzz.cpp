// libFuzzer target: the dataset spec reader, il::scenes::loadDatasetSpec (scenes/dataset.cpp),
// with the labels CSV and globs it reads.
//
// The spec is <temp>/spec.json; the folder holds a template scene (template.json, the
// library's sweep_chair), a labels file and a few mesh files for globs to match. Library
// scene names ("pour_cup") resolve as in the CLI. Documents naming paths outside the folder
// are skipped (fuzz_util.h): a glob of "/**" would walk the whole machine.
#include <cstddef>
#include <cstdint>
#include <fstream>
#include <sstream>
#include <string>

#include "fuzz_util.h"
#include "il/scenes/dataset.h"

namespace {

const std::filesystem::path& specFolder() {
  static const std::filesystem::path dir = [] {
    const auto d = il::fuzz::tempDir();
    std::filesystem::create_directories(d / "meshes" / "chair");
    for (const char* name : {"meshes/chair/a.obj", "meshes/chair/b.obj", "meshes/c.off"}) {
      il::fuzz::writeBytes(d / name, "v 0 0 0\n");
    }
    il::fuzz::writeBytes(d / "labels.csv", "object,label\nmeshes/c.off,plate\n");
    std::ifstream in(il::scenes::resolveScenePath("sweep_chair"), std::ios::binary);
    std::ostringstream scene;
    scene << in.rdbuf();
    il::fuzz::writeBytes(d / "template.json", scene.str());
    return d;
  }();
  return dir;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  if (il::fuzz::namesOutsidePath(text)) return 0;
  const auto path = specFolder() / "spec.json";
  il::fuzz::writeBytes(path, text);
  il::fuzz::expectIlErrors([&] {
    const il::scenes::DatasetSpec spec = il::scenes::loadDatasetSpec(path);
    (void)il::scenes::datasetItems(spec);
  });
  return 0;
}
