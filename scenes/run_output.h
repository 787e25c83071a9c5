#pragma once
/// @file
/// @brief The output folder of a run: files appear there only when the whole run succeeded.
///
/// A run writes everything into `OUT/.incomplete/` and publish() then moves it into `OUT`,
/// after removing what an earlier run of the project left there (only files by the names
/// the project writes: signature.*, run.json, the visual files, `particles_<k>/` frames).
/// A run that fails leaves `OUT` as it was, with its partial files in `.incomplete/`, which
/// the next run clears. Files the project did not write are never touched.

#include <filesystem>

namespace il::scenes {

class RunOutput {
 public:
  /// @brief Checks that `dir` is (or can be made) a writable folder, before anything runs,
  /// and starts an empty staging folder inside it.
  /// @throw IoError naming the folder when it is a file, cannot be created or written.
  explicit RunOutput(std::filesystem::path dir);

  /// Where this run writes its files.
  const std::filesystem::path& staging() const { return staging_; }

  /// @brief Moves the staged files into the folder: the visual files first, the signature
  /// files then, run.json last (its presence marks a complete run).
  /// @throw IoError naming the file that could not be moved.
  void publish();

 private:
  std::filesystem::path dir_, staging_;
};

}  // namespace il::scenes
