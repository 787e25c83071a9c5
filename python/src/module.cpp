// The compiled part of the Python package interaction_landscapes (docs/python.md): the
// library's errors as Python exceptions, signatures, runs, drivers and datasets.
#include <cstdlib>

#include <pybind11/stl.h>

#include "bindings.h"
#include "il/core/cpu_features.h"
#include "il/core/error.h"

namespace il::python {
namespace {

// The exception classes, created once when the module is imported and alive as long as the
// interpreter (module attributes hold them too). pybind11's translators are plain function
// pointers, so the translator finds them here.
struct ErrorClasses {
  PyObject* base = nullptr;
  PyObject* config = nullptr;
  PyObject* io = nullptr;
  PyObject* data = nullptr;
  PyObject* incompatible = nullptr;
  PyObject* runtime = nullptr;
};
ErrorClasses errorClasses;

PyObject* newError(py::module_& m, const char* name, py::tuple bases, const char* doc) {
  const std::string qualified = std::string("interaction_landscapes.") + name;
  PyObject* cls = PyErr_NewExceptionWithDoc(qualified.c_str(), doc, bases.ptr(), nullptr);
  if (!cls) throw py::error_already_set();
  m.add_object(name, py::handle(cls));  // add_object keeps its own reference
  return cls;
}

void translate(std::exception_ptr p) {
  // Most derived first: every class below is an il::Error.
  try {
    if (p) std::rethrow_exception(p);
  } catch (const ConfigError& e) {
    PyErr_SetString(errorClasses.config, e.what());
  } catch (const IoError& e) {
    PyErr_SetString(errorClasses.io, e.what());
  } catch (const DataError& e) {
    PyErr_SetString(errorClasses.data, e.what());
  } catch (const IncompatibleError& e) {
    PyErr_SetString(errorClasses.incompatible, e.what());
  } catch (const RuntimeFailure& e) {
    PyErr_SetString(errorClasses.runtime, e.what());
  } catch (const Error& e) {
    PyErr_SetString(errorClasses.base, e.what());
  }
}

}  // namespace

void bindErrors(py::module_& m) {
  py::handle exception(PyExc_Exception);
  errorClasses.base = newError(m, "Error", py::make_tuple(exception),
                               "Base of every error the library raises; the message is the "
                               "CLI's one-line message.");
  py::handle base(errorClasses.base);
  errorClasses.config =
      newError(m, "ConfigError", py::make_tuple(base, py::handle(PyExc_ValueError)),
               "A parameter, scene file or argument is invalid (names the JSON path or field).");
  errorClasses.io = newError(m, "IoError", py::make_tuple(base, py::handle(PyExc_OSError)),
                             "A file cannot be read, written or parsed (names the file).");
  errorClasses.data =
      newError(m, "DataError", py::make_tuple(base, py::handle(PyExc_ValueError)),
               "Input data is unusable: empty mesh, NaN coordinate, inconsistent arrays.");
  errorClasses.incompatible =
      newError(m, "IncompatibleError", py::make_tuple(base, py::handle(PyExc_ValueError)),
               "Two signatures cannot be compared; names the setting that differs.");
  errorClasses.runtime =
      newError(m, "RuntimeFailure", py::make_tuple(base, py::handle(PyExc_RuntimeError)),
               "A simulation or capture stopped because it became invalid.");
  py::register_exception_translator(&translate);
}

std::filesystem::path toPath(py::handle obj) {
  const py::object fspath = py::module_::import("os").attr("fspath")(obj);
  if (!py::isinstance<py::str>(fspath)) {
    throw py::type_error("expected a str or os.PathLike path naming a file, got bytes");
  }
  return std::filesystem::path(fspath.cast<std::string>());
}

bool isPathLike(py::handle obj) {
  return py::isinstance<py::str>(obj) || py::hasattr(obj, "__fspath__");
}

ThreadLimit::ThreadLimit(std::optional<std::size_t> threads) {
  if (!threads) return;
  if (*threads < 1) throw ConfigError("threads must be >= 1, got 0");
  control_ =
      std::make_unique<tbb::global_control>(tbb::global_control::max_allowed_parallelism, *threads);
}

ProgressFn progressFrom(py::object callback) {
  SharedObject shared(std::move(callback));
  return [shared](std::string_view stage, double fraction) {
    py::gil_scoped_acquire gil;
    if (PyErr_CheckSignals() != 0) throw py::error_already_set();
    if (!shared.get().is_none()) shared.get()(py::str(stage.data(), stage.size()), fraction);
  };
}

SharedObject::SharedObject(py::object obj) : holder_(std::make_shared<Holder>()) {
  holder_->obj = std::move(obj);
}

SharedObject::Holder::~Holder() {
  if (!obj) return;
  py::gil_scoped_acquire gil;
  obj = py::object();
}

}  // namespace il::python

PYBIND11_MODULE(_core, m) {
  m.doc() =
      "Interaction landscapes (Pirk et al., ACM TOG 2017): the compiled core of the "
      "interaction_landscapes package. See docs/python.md.";
  m.attr("__version__") = IL_VERSION;
  // Before anything else runs: a build for another CPU says so instead of crashing.
  il::requireCpuSupport();
  il::python::bindErrors(m);
  il::python::bindSignature(m);
  il::python::bindDrivers(m);
  il::python::bindRun(m);
  il::python::bindDataset(m);
}
