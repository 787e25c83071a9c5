#pragma once
/// @file
/// @brief Motion drivers written in Python, seen by the pipeline as drivers::MotionDriver.
///
/// ## The Python driver protocol (docs/python.md)
/// An object with
/// - `advance(dt)`: moves its state forward by `dt` seconds;
/// - attributes (or properties) `ids` (n integers), `positions` and `velocities` ((n, 3)
///   numbers, world units and units per second), read at construction and after every
///   `advance`;
/// - optionally `finished()` (or a `finished` attribute): true when it has no more motion;
/// - optionally `kind`: a name for messages and the pipeline hash (default: its class name).
///
/// ## Zero copy
/// `ids` as uint64 and `positions` / `velocities` as float32 (n, 3), C-contiguous and
/// aligned, are viewed in place: the spans point into the arrays' own memory. Anything else
/// (float64, lists, strided slices, int64 ids) is converted once per step into a private
/// array of that layout. Either way the wrapper holds a reference to the arrays the view
/// points into until the next step replaces them, so that a driver that rebinds
/// `self.positions` to a new array does not free memory the recorder is reading.
///
/// ## Threads and the GIL
/// A run releases the GIL. `advance` takes it, calls Python, reads the arrays and lets it
/// go again; `particles()`, `finished()` and `kind()` return values cached at that moment,
/// so the capture loop and the recorder's TBB workers read raw memory without the GIL. The
/// arrays must not be modified by other Python threads while a run is in progress (the
/// recorder reads them between two `advance` calls).

#include <array>
#include <memory>
#include <string>

#include "bindings.h"
#include "il/drivers/motion_driver.h"

namespace il::python {

/// @brief The adaptor of a Python object that follows the driver protocol.
class PyDriver final : public drivers::MotionDriver {
 public:
  /// @brief Wraps `driver` and reads its first particles. Call with the GIL held.
  /// @param where names the driver in messages ("scene.json: /drivers/0"); empty: its kind.
  /// @throw py::type_error when the object lacks the protocol; DataError for unusable arrays.
  PyDriver(py::object driver, std::string where);
  /// Takes the GIL to drop the references (the pipeline destroys drivers without it).
  ~PyDriver() override;

  ParticleView particles() const override { return view_; }
  bool finished() const override { return finished_; }
  std::string kind() const override { return kind_; }

  /// Per array (ids, positions, velocities): whether the last step had to convert it.
  const std::array<bool, 3>& converted() const { return converted_; }

 protected:
  void onAdvance(double dtSeconds) override;

 private:
  /// Reads the arrays and finished() after construction and each advance (GIL held).
  void refresh();

  py::object driver_;
  py::object ids_, positions_, velocities_;  // the arrays view_ points into
  ParticleView view_;
  std::array<bool, 3> converted_{false, false, false};
  bool finished_ = false;
  std::string kind_;
  std::string where_;
};

/// @brief A native (C++) driver owned by a Python object, used where the pipeline needs a
/// driver of its own (scene-file factories); forwards every call to it.
class BorrowedDriver final : public drivers::MotionDriver {
 public:
  /// @throw ConfigError when the driver has already advanced (a capture starts at t = 0).
  BorrowedDriver(py::object owner, drivers::MotionDriver& driver);

  ParticleView particles() const override { return driver_->particles(); }
  bool finished() const override { return driver_->finished(); }
  std::string kind() const override { return driver_->kind(); }

 protected:
  void onAdvance(double dtSeconds) override { driver_->advance(dtSeconds); }

 private:
  SharedObject owner_;
  drivers::MotionDriver* driver_;
};

/// @brief The pipeline's driver for a Python argument: a native driver (a bound
/// MotionDriver subclass) borrowed, anything else through PyDriver. GIL held.
std::unique_ptr<drivers::MotionDriver> adoptDriver(py::object driver, const std::string& where);

}  // namespace il::python
