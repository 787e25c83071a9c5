#include "il/scenes/run_output.h"

#include <algorithm>
#include <fstream>
#include <regex>
#include <string>
#include <vector>

#include "il/core/error.h"

namespace il::scenes {
namespace fs = std::filesystem;
namespace {

/// Names of the files a run writes at the top of its folder, in publishing order.
const std::vector<std::string>& runFiles() {
  static const std::vector<std::string> kFiles{
      "signature.svg",    "preview.png",        "object.vtk", "sensors.vtk",
      "trajectories.vtk", "fields.vtk",         "fields.vdb", "sensor_index.vdb",
      "signature.sig",    "signature.sig.json", "run.json"};
  return kFiles;
}

bool isFramesFolder(const fs::path& p) {
  static const std::regex kName("particles_[0-9]+");
  return std::regex_match(p.filename().string(), kName);
}

/// Frames the project writes into a particles_<k> folder (fluid_000012.vtk, ...) and their
/// ParaView indices (fluid.vtk.series, ...); particles_*.vtk and frames.pvd are names of
/// earlier versions.
bool isFrameFile(const fs::path& p) {
  static const std::regex kName(
      "(fluid|boundary|mesh|motion|particles)(_[0-9]{6}\\.vtk|\\.vtk\\.series)|frames\\.pvd");
  return std::regex_match(p.filename().string(), kName);
}

std::string quoted(const fs::path& p) {
  return "'" + p.string() + "'";
}

/// Removes what an earlier run wrote into `dir` (by name), nothing else.
void removeEarlierRun(const fs::path& dir) {
  std::error_code ec;
  for (const std::string& name : runFiles()) fs::remove(dir / name, ec);
  for (const auto& entry : fs::directory_iterator(dir, ec)) {
    if (!entry.is_directory() || !isFramesFolder(entry.path())) continue;
    for (const auto& frame : fs::directory_iterator(entry.path(), ec)) {
      if (frame.is_regular_file() && isFrameFile(frame.path())) fs::remove(frame.path(), ec);
    }
    fs::remove(entry.path(), ec);  // only when now empty
  }
}

void moveInto(const fs::path& from, const fs::path& to) {
  std::error_code ec;
  fs::rename(from, to, ec);
  if (ec)
    throw IoError(quoted(to) + ": cannot move the run's file into place (" + ec.message() + ")");
}

}  // namespace

RunOutput::RunOutput(fs::path dir) : dir_(std::move(dir)), staging_(dir_ / ".incomplete") {
  std::error_code ec;
  if (fs::exists(dir_, ec) && !fs::is_directory(dir_, ec)) {
    throw IoError(quoted(dir_) + ": the output folder is a file");
  }
  fs::create_directories(dir_, ec);
  if (ec) throw IoError(quoted(dir_) + ": cannot create the output folder (" + ec.message() + ")");
  fs::remove_all(staging_, ec);  // a failed run's partial files
  fs::create_directories(staging_, ec);
  const fs::path probe = staging_ / ".write_test";
  if (ec || !std::ofstream(probe)) {
    throw IoError(quoted(dir_) + ": cannot write into the output folder" +
                  (ec ? " (" + ec.message() + ")" : std::string()));
  }
  fs::remove(probe, ec);
}

void RunOutput::publish() {
  removeEarlierRun(dir_);
  std::error_code ec;
  // Frame folders first (whole folders: their files are this run's only).
  for (const auto& entry : fs::directory_iterator(staging_)) {
    if (entry.is_directory()) {
      const fs::path target = dir_ / entry.path().filename();
      if (fs::exists(target, ec)) {  // a folder of the user's files by our name: merge
        for (const auto& frame : fs::directory_iterator(entry.path())) {
          moveInto(frame.path(), target / frame.path().filename());
        }
      } else {
        moveInto(entry.path(), target);
      }
    }
  }
  for (const std::string& name : runFiles()) {
    if (fs::exists(staging_ / name, ec)) moveInto(staging_ / name, dir_ / name);
  }
  fs::remove_all(staging_, ec);
}

}  // namespace il::scenes
