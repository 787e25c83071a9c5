#pragma once
/// @file
/// @brief What the `landscape experiments` share (internal to il::apps): the run context and
/// the helpers every experiment uses. cmd_experiments.cpp lists and runs the experiments;
/// experiments_distance.cpp holds the two about the signature distance itself.

#include <chrono>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "il/apps/command.h"
#include "il/scenes/dataset.h"
#include "il/scenes/dataset_folder.h"

namespace il::apps::experiment {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

struct Context {
  fs::path out;  ///< OUT/<experiment>
  bool reduced = false;
  const CommonOptions& common;
  Clock::time_point start = Clock::now();  ///< result.md gives the time since
};

/// A figure with `digits` decimals; "n/a" for NaN or infinity.
std::string fixed(double v, int digits = 3);
/// A dataset spec of the library (scenes/datasets/NAME.json).
scenes::DatasetSpec librarySpec(const std::string& name);
/// Runs (or resumes) `spec` into `dir` and reads the folder back.
/// @throw RuntimeFailure when an item failed.
scenes::DatasetFolder runSpec(const scenes::DatasetSpec& spec, const fs::path& dir,
                              const CommonOptions& common);
/// Writes OUT/<experiment>/result.md: the title, the run's kind, seed and time, `body`.
void writeResult(const Context& c, const std::string& title, const std::string& body);
/// mAP and overall external / internal distance ratio of labelled signatures.
std::pair<double, double> separation(const std::vector<landscape::Signature>& sigs,
                                     const std::vector<std::string>& labels);

/// Issue 14: the paper's attribute weights against weights fitted across families.
void weightsExperiment(const Context& c);
/// Issue 14: the signature's class ratio at 16, 8 and 4 bins against D2's.
void marginExperiment(const Context& c);

}  // namespace il::apps::experiment
