// libFuzzer target: the labels CSV reader, il::scenes::applyLabels (scenes/dataset.cpp).
//
// The CSV labels a fixed object list as a dataset would hold it: a builtin spec, a plain
// path and the files of a glob, all in the target's own folder.
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "fuzz_util.h"
#include "il/scenes/dataset.h"

namespace {

const std::vector<il::scenes::DatasetObject>& objectList() {
  static const std::vector<il::scenes::DatasetObject> objects = [] {
    const auto dir = il::fuzz::tempDir();
    std::filesystem::create_directories(dir / "meshes" / "chair");
    for (const char* name : {"meshes/chair/a.obj", "meshes/chair/b.obj", "meshes/c.off"}) {
      il::fuzz::writeBytes(dir / name, "v 0 0 0\n");
    }
    std::vector<il::scenes::DatasetObject> list;
    for (const char* arg : {"builtin:cup?seed=3", "meshes/c.off", "meshes/*/*.obj"}) {
      for (auto& o : il::scenes::expandObjects(arg, dir)) list.push_back(std::move(o));
    }
    return list;
  }();
  return objects;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  std::vector<il::scenes::DatasetObject> objects = objectList();
  const auto csv = il::fuzz::tempDir() / "labels.csv";
  il::fuzz::writeBytes(csv, std::string_view(reinterpret_cast<const char*>(data), size));
  std::size_t unused = 0;
  if (!il::fuzz::expectIlErrors([&] { unused = il::scenes::applyLabels(csv, objects); })) return 0;
  // Every row names one object (or none of the list): more unused rows than there are
  // lines in the file cannot be.
  std::size_t lines = 1;
  for (std::size_t i = 0; i < size; ++i) lines += data[i] == '\n';
  if (unused > lines) il::fuzz::fail("applyLabels counted more unused rows than lines");
  for (std::size_t i = 0; i < objects.size(); ++i) {
    if (objects[i].object != objectList()[i].object)
      il::fuzz::fail("applyLabels changed an object");
  }
  return 0;
}
