#pragma once
/// @file
/// @brief How the `landscape` tool's subcommands plug in: each `cmd_*.cpp` registers its
/// subcommands with a CommandSet; main() parses, then runs the chosen one's action.

#include <cstdint>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <CLI/CLI.hpp>

#include "il/analysis/distance_matrix.h"
#include "il/core/progress.h"
#include "il/scenes/dataset_folder.h"
#include "il/scenes/driver_registry.h"

namespace il::apps {

/// Options every subcommand accepts.
struct CommonOptions {
  /// Driver types scene files may name: the built-in ones and those runCli was given.
  scenes::DriverRegistry drivers;
  std::optional<std::size_t> threads;
  std::optional<std::uint64_t> seed;
  bool quiet = false;
};

/// The subcommands and what each does when chosen. Actions throw il::Error on bad input;
/// main() turns that into a one-line message and exit code 1.
class CommandSet {
 public:
  CommandSet(CLI::App& app, CommonOptions& common) : app_(app), common_(common) {}

  /// Adds subcommand `name` with --threads, --seed and -q; `action` runs when it is chosen.
  CLI::App* add(const std::string& name, const std::string& description,
                std::function<void()> action);
  /// Adds a nested subcommand (e.g. `dataset merge`) under `parent`.
  CLI::App* add(CLI::App* parent, const std::string& name, const std::string& description,
                std::function<void()> action);

  CommonOptions& common() { return common_; }
  /// Runs the action of the chosen (deepest) subcommand; false when none was chosen.
  bool runChosen() const;

 private:
  CLI::App& app_;
  CommonOptions& common_;
  std::vector<std::pair<CLI::App*, std::function<void()>>> actions_;
};

/// Prints stage progress on stderr with the stage's elapsed time and the time left: a bar
/// rewritten in place on a terminal, a line every 10 % otherwise (none for a stage that ends
/// within a second). Quiet printers print
/// nothing.
ProgressFn makeProgressPrinter(bool quiet);

/// A duration as people read it: "12.3 s", "4.5 min", "2.0 h".
std::string formatSeconds(double seconds);

/// @brief The distances between a dataset's items by `descriptor`: "signature" (default
/// weights), "d2" or "lfd" (geometry baselines, cached per item under `cacheDir` as the
/// analysis commands do). Defined in cmd_analysis.cpp; the experiments use it too.
analysis::DistanceMatrix descriptorDistances(const scenes::DatasetFolder& ds,
                                             const std::string& descriptor,
                                             const std::filesystem::path& cacheDir,
                                             const CommonOptions& common);

// Registration functions, one per cmd_*.cpp.
void registerRunCommands(CommandSet& commands);
void registerDatasetCommands(CommandSet& commands);
void registerAnalysisCommands(CommandSet& commands);
void registerSaliencyCommands(CommandSet& commands);
void registerExperimentCommands(CommandSet& commands);

}  // namespace il::apps
