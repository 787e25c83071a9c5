#pragma once
/// @file
/// @brief Pieces shared by the binding sources of the Python module
/// `interaction_landscapes._core` (docs/python.md). Each bind*() adds one family of names.

#include <cstddef>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>

#include <pybind11/pybind11.h>
#include <tbb/global_control.h>

#include "il/core/progress.h"
#include "il/landscape/signature.h"
#include "il/scenes/pipeline.h"

namespace il::python {

namespace py = pybind11;

void bindErrors(py::module_& m);
void bindSignature(py::module_& m);
void bindDrivers(py::module_& m);
void bindRun(py::module_& m);
void bindDataset(py::module_& m);

/// What a run adds to its signature (Signature.run in Python; run.json's figures).
struct RunInfo {
  scenes::RunTimings timings;
  std::size_t samples = 0;
  std::size_t recorder_bytes = 0;
};

/// The Python Signature: the library's signature plus, for one made by a run, its figures.
struct PySignature {
  landscape::Signature value;
  std::optional<RunInfo> run;
};

/// A str or os.PathLike argument as a path (os.fspath, so pathlib works).
std::filesystem::path toPath(py::handle obj);
/// True for str and os.PathLike arguments.
bool isPathLike(py::handle obj);

/// @brief Attribute weights from a Python argument: None (the defaults), a dict naming
/// some attributes (the others keep the defaults, as `--weights` does), a sequence of six
/// values in ATTRIBUTES order, or a str / PathLike naming a weights.json file.
/// @throw ConfigError (unknown name, bad value), IoError (unreadable file).
landscape::AttributeWeights weightsFrom(py::handle obj);

/// @brief Limits TBB to `threads` workers while it lives (as `--threads` does); no limit for
/// nullopt. @throw ConfigError for threads < 1.
class ThreadLimit {
 public:
  explicit ThreadLimit(std::optional<std::size_t> threads);

 private:
  std::unique_ptr<tbb::global_control> control_;
};

/// @brief The progress function a run calls with the GIL released: it takes the GIL, lets
/// Python see pending signals (Ctrl-C raises KeyboardInterrupt out of the run) and calls
/// `callback(stage, fraction)` when one was given (None: signals only).
ProgressFn progressFrom(py::object callback);

/// @brief A Python object reference that C++ may copy and drop without holding the GIL
/// (std::function captures, drivers destroyed inside a run): the last owner takes the GIL
/// to release it.
class SharedObject {
 public:
  SharedObject() = default;
  explicit SharedObject(py::object obj);
  /// The object; call with the GIL held.
  const py::object& get() const { return holder_->obj; }

 private:
  struct Holder {
    py::object obj;
    ~Holder();
  };
  std::shared_ptr<Holder> holder_;
};

}  // namespace il::python
