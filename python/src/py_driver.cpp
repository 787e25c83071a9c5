#include "py_driver.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <vector>

#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include "il/core/error.h"

namespace il::python {
namespace {

/// numpy's "aligned" requirement, so that a view of misaligned bytes (np.frombuffer at an odd
/// offset) is converted rather than read as Vec3f through a misaligned pointer.
// The zero-copy view reads float32 (n, 3) rows as Vec3f: three packed floats.
static_assert(sizeof(Vec3f) == 3 * sizeof(float) && alignof(Vec3f) == alignof(float));

constexpr int kAligned = py::detail::npy_api::NPY_ARRAY_ALIGNED_;
template <typename T>
using Contiguous = py::array_t<T, py::array::c_style | py::array::forcecast | kAligned>;

std::string shapeText(const py::array& a) {
  std::string s = "(";
  for (py::ssize_t d = 0; d < a.ndim(); ++d) {
    s += (d ? ", " : "") + std::to_string(a.shape(d));
  }
  return s + (a.ndim() == 1 ? ",)" : ")");
}

/// The data pointer of `obj` when it is an ndarray, else nullptr.
const void* dataOf(py::handle obj) {
  return py::isinstance<py::array>(obj) ? py::reinterpret_borrow<py::array>(obj).data() : nullptr;
}

/// `obj` as an array of numbers: an ndarray as is, anything else through numpy.asarray.
py::array asArray(py::handle obj, const std::string& where, const char* name) {
  if (py::isinstance<py::array>(obj)) return py::reinterpret_borrow<py::array>(obj);
  try {
    return py::module_::import("numpy").attr("asarray")(obj);
  } catch (const py::error_already_set&) {
    throw DataError(where + ": " + name + " is not an array (" +
                    std::string(py::str(py::type::of(obj).attr("__name__"))) + ")");
  }
}

/// ids as contiguous uint64; `converted` tells whether a copy was made.
py::object idsArray(py::handle obj, const std::string& where, bool& converted) {
  const py::array a = asArray(obj, where, "ids");
  const char kind = a.dtype().kind();
  if (kind != 'u' && kind != 'i') {
    throw DataError(where + ": ids must be integers (uint64 for zero copy), got dtype " +
                    std::string(py::str(a.dtype())));
  }
  if (a.ndim() != 1) {
    throw DataError(where + ": ids must be one-dimensional, got shape " + shapeText(a));
  }
  if (kind == 'i' && a.size() > 0 && py::bool_(a.attr("min")() < py::int_(0))) {
    throw DataError(where + ": ids must not be negative");
  }
  auto out = Contiguous<std::uint64_t>::ensure(a);
  if (!out) throw py::error_already_set();
  converted = out.data() != dataOf(obj);
  return out;
}

/// positions or velocities as contiguous float32 (n, 3).
py::object vectorArray(py::handle obj, const std::string& where, const char* name, py::ssize_t n,
                       bool& converted) {
  const py::array a = asArray(obj, where, name);
  const char kind = a.dtype().kind();
  if (kind != 'f' && kind != 'i' && kind != 'u') {
    throw DataError(where + ": " + name + " must be numbers (float32 for zero copy), got dtype " +
                    std::string(py::str(a.dtype())));
  }
  if (a.ndim() != 2 || a.shape(0) != n || a.shape(1) != 3) {
    throw DataError(where + ": " + name + " must have shape (n, 3) with n = len(ids) = " +
                    std::to_string(n) + ", got " + shapeText(a));
  }
  auto out = Contiguous<float>::ensure(a);
  if (!out) throw py::error_already_set();
  converted = out.data() != dataOf(obj);
  return out;
}

std::string kindOf(const py::object& driver) {
  py::object kind = py::getattr(driver, "kind", py::none());
  if (PyCallable_Check(kind.ptr())) kind = kind();
  if (kind.is_none()) return py::str(py::type::of(driver).attr("__name__"));
  return py::str(kind);
}

/// @brief The C++ twin of python/examples/vortex_driver.py's Vortex, for
/// python/bench_driver.py: the same float32 operations in the same order, on a copy of the
/// same initial arrays. Particles circle the vertical axis through `center` at angular
/// speed omega / (1 + r^2 / radius^2) and rise at `rise`; one that passes `top` re-enters
/// `top - bottom` lower with a fresh id.
class ReferenceVortexDriver final : public drivers::MotionDriver {
 public:
  struct Settings {
    std::array<double, 2> center{0.0, 0.0};
    double radius = 1.5, bottom = 0.0, top = 3.0, omega = 3.0, rise = 0.4;
  };

  ReferenceVortexDriver(std::vector<ParticleId> ids, std::vector<Vec3f> positions,
                        const Settings& s)
      : s_(s), ids_(std::move(ids)), x_(std::move(positions)), v_(x_.size()) {
    if (ids_.size() != x_.size()) {
      throw DataError("_ReferenceDriver: ids and positions differ in length");
    }
    for (ParticleId id : ids_) nextId_ = std::max(nextId_, id + 1);
    const float cx = static_cast<float>(s_.center[0]), cy = static_cast<float>(s_.center[1]);
    for (std::size_t i = 0; i < x_.size(); ++i) {
      const float dx = x_[i].x() - cx, dy = x_[i].y() - cy;
      const float w = angularSpeed(dx, dy);
      v_[i] = Vec3f(-w * dy, w * dx, static_cast<float>(s_.rise));
    }
  }

  ParticleView particles() const override { return {ids_, x_, v_}; }
  bool finished() const override { return false; }
  std::string kind() const override { return "vortex"; }

 protected:
  void onAdvance(double dt) override { step(static_cast<float>(dt), s_.rise * dt); }

 private:
  // numpy's float32 arithmetic with Python-float scalars: each scalar is rounded to
  // float32 first, a product of two Python floats (rise * dt) is rounded after.
  float angularSpeed(float dx, float dy) const {
    const float invR2 = static_cast<float>(1.0 / (s_.radius * s_.radius));
    return static_cast<float>(s_.omega) / (1.0f + (dx * dx + dy * dy) * invR2);
  }

  void step(float h, double riseStep) {
    const float cx = static_cast<float>(s_.center[0]), cy = static_cast<float>(s_.center[1]);
    const float rise = static_cast<float>(s_.rise);
    const float dz = static_cast<float>(riseStep), top = static_cast<float>(s_.top);
    const float height = static_cast<float>(s_.top - s_.bottom);
    for (std::size_t i = 0; i < x_.size(); ++i) {
      const float dx = x_[i].x() - cx, dy = x_[i].y() - cy;
      const float w = angularSpeed(dx, dy);
      const float a = w * h;
      const float c = std::cos(a), s = std::sin(a);
      const float nx = c * dx - s * dy, ny = s * dx + c * dy;
      x_[i] = Vec3f(cx + nx, cy + ny, x_[i].z() + dz);
      v_[i] = Vec3f(-w * ny, w * nx, rise);
    }
    for (std::size_t i = 0; i < x_.size(); ++i) {
      if (x_[i].z() > top) {
        x_[i].z() -= height;
        ids_[i] = nextId_++;
      }
    }
  }

  Settings s_;
  std::vector<ParticleId> ids_;
  std::vector<Vec3f> x_, v_;
  ParticleId nextId_ = 0;
};

py::tuple particleArrays(const drivers::MotionDriver& d) {
  const ParticleView view = d.particles();
  const auto n = static_cast<py::ssize_t>(view.size());
  py::array_t<std::uint64_t> ids(n);
  py::array_t<float> x({n, py::ssize_t{3}}), v({n, py::ssize_t{3}});
  std::copy(view.ids.begin(), view.ids.end(), ids.mutable_data());
  std::memcpy(x.mutable_data(), view.positions.data(), view.size() * sizeof(Vec3f));
  std::memcpy(v.mutable_data(), view.velocities.data(), view.size() * sizeof(Vec3f));
  return py::make_tuple(ids, x, v);
}

}  // namespace

PyDriver::PyDriver(py::object driver, std::string where)
    : driver_(std::move(driver)), kind_(kindOf(driver_)), where_(std::move(where)) {
  if (where_.empty()) where_ = "Python driver '" + kind_ + "'";
  for (const char* name : {"advance", "ids", "positions", "velocities"}) {
    if (!py::hasattr(driver_, name)) {
      throw py::type_error(where_ + ": a Python driver needs advance(dt), ids, positions and " +
                           "velocities (docs/python.md); it has no '" + name + "'");
    }
  }
  refresh();
}

PyDriver::~PyDriver() {
  py::gil_scoped_acquire gil;
  ids_ = py::object();
  positions_ = py::object();
  velocities_ = py::object();
  driver_ = py::object();
}

void PyDriver::onAdvance(double dtSeconds) {
  py::gil_scoped_acquire gil;
  driver_.attr("advance")(dtSeconds);
  refresh();
}

void PyDriver::refresh() {
  std::array<bool, 3> converted{};
  py::object ids = idsArray(driver_.attr("ids"), where_, converted[0]);
  const py::ssize_t n = py::reinterpret_borrow<py::array>(ids).shape(0);
  py::object x = vectorArray(driver_.attr("positions"), where_, "positions", n, converted[1]);
  py::object v = vectorArray(driver_.attr("velocities"), where_, "velocities", n, converted[2]);
  bool finished = false;
  if (py::object f = py::getattr(driver_, "finished", py::none()); !f.is_none()) {
    finished = py::bool_(PyCallable_Check(f.ptr()) ? f() : f);
  }
  // Committed together: until here the view still points into the previous arrays.
  const auto count = static_cast<std::size_t>(n);
  view_.ids = {static_cast<const ParticleId*>(py::reinterpret_borrow<py::array>(ids).data()),
               count};
  view_.positions = {static_cast<const Vec3f*>(py::reinterpret_borrow<py::array>(x).data()), count};
  view_.velocities = {static_cast<const Vec3f*>(py::reinterpret_borrow<py::array>(v).data()),
                      count};
  ids_ = std::move(ids);
  positions_ = std::move(x);
  velocities_ = std::move(v);
  converted_ = converted;
  finished_ = finished;
}

BorrowedDriver::BorrowedDriver(py::object owner, drivers::MotionDriver& driver)
    : owner_(std::move(owner)), driver_(&driver) {
  if (driver.timeSeconds() != 0.0) {
    throw ConfigError("the " + driver.kind() + " driver is at t = " +
                      std::to_string(driver.timeSeconds()) + " s; a capture starts at t = 0");
  }
}

std::unique_ptr<drivers::MotionDriver> adoptDriver(py::object driver, const std::string& where) {
  if (py::isinstance<drivers::MotionDriver>(driver)) {
    auto& native = driver.cast<drivers::MotionDriver&>();
    return std::make_unique<BorrowedDriver>(std::move(driver), native);
  }
  return std::make_unique<PyDriver>(std::move(driver), where);
}

void bindDrivers(py::module_& m) {
  py::class_<drivers::MotionDriver>(m, "_NativeDriver",
                                    "A driver implemented in C++ (see _ReferenceDriver).")
      .def("advance", &drivers::MotionDriver::advance, py::arg("dt"))
      .def("finished", &drivers::MotionDriver::finished)
      .def_property_readonly("kind", &drivers::MotionDriver::kind)
      .def_property_readonly("time_seconds", &drivers::MotionDriver::timeSeconds)
      .def("particles", &particleArrays, "Copies of (ids, positions, velocities).");

  using Vortex = ReferenceVortexDriver;
  py::class_<Vortex, drivers::MotionDriver>(
      m, "_ReferenceDriver",
      "The C++ twin of examples/vortex_driver.py's Vortex (python/bench_driver.py).")
      .def(py::init([](const Contiguous<std::uint64_t>& ids, const Contiguous<float>& positions,
                       std::array<double, 2> center, double radius, double bottom, double top,
                       double omega, double rise) {
             if (ids.ndim() != 1 || positions.ndim() != 2 || positions.shape(1) != 3) {
               throw DataError("_ReferenceDriver: ids must be (n,) and positions (n, 3)");
             }
             std::vector<ParticleId> idv(ids.data(), ids.data() + ids.size());
             std::vector<Vec3f> x(static_cast<std::size_t>(positions.shape(0)));
             const auto p = positions.unchecked<2>();
             for (std::size_t i = 0; i < x.size(); ++i) x[i] = Vec3f(p(i, 0), p(i, 1), p(i, 2));
             return std::make_unique<Vortex>(
                 std::move(idv), std::move(x),
                 Vortex::Settings{center, radius, bottom, top, omega, rise});
           }),
           py::arg("ids"), py::arg("positions"), py::arg("center") = std::array<double, 2>{0, 0},
           py::arg("radius") = 1.5, py::arg("bottom") = 0.0, py::arg("top") = 3.0,
           py::arg("omega") = 3.0, py::arg("rise") = 0.4);

  m.def(
      "_inspect_view",
      [](py::object driver) {
        PyDriver d(driver, "");
        const ParticleView v = d.particles();
        py::dict out;
        out["size"] = v.size();
        out["ids_address"] = reinterpret_cast<std::uintptr_t>(v.ids.data());
        out["positions_address"] = reinterpret_cast<std::uintptr_t>(v.positions.data());
        out["velocities_address"] = reinterpret_cast<std::uintptr_t>(v.velocities.data());
        out["converted"] = py::make_tuple(d.converted()[0], d.converted()[1], d.converted()[2]);
        out["finished"] = d.finished();
        out["kind"] = d.kind();
        return out;
      },
      py::arg("driver"),
      "How the pipeline sees a Python driver's current arrays (tests, docs/python.md): the "
      "addresses it reads and which arrays it had to convert.");
}

}  // namespace il::python
