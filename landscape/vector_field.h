#pragma once
/// @file
/// @brief One sensor's discretised vector field, its gradient tensor and the Appendix's
/// first-order attributes.
///
/// ## Conventions (documented choices where the paper is silent)
/// - The sensor region is split into res^3 cells. A cell is *active* when at least one
///   trajectory sample fell into it; only active cells carry attribute values.
/// - Cell vector u = Σ u_k / F, F = sample count (time-variant) or |Σ u_k| (normalized;
///   a cell whose samples cancel exactly gets u = 0).
/// - The gradient is taken with respect to sensor-relative coordinates ξ = x / r, r the
///   sensor size (cube root of its volume): T = r ∇u. Attribute values then carry the units
///   of u (m/s in time-variant mode, none in normalized mode), do not depend on the field
///   resolution, and the same flow gives comparable values in fine and coarse sensors.
/// - Derivative along axis j at an active cell: central difference when both neighbours
///   along j are active, one-sided when exactly one is, and 0 when neither is (an inactive
///   cell is "no information", not "zero velocity", so it must not create a false jump).
///   The sensor border is treated like an inactive neighbour.

#include <array>
#include <cstdint>
#include <vector>

#include "il/core/types.h"
#include "il/landscape/signature.h"

namespace il::landscape {

/// Magnitudes derived from a gradient tensor T (Appendix).
struct FlowAttributes {
  float tensor = 0.f;      ///< sqrt(1/2 Σ T_ij^2)
  float dilatation = 0.f;  ///< sqrt(Σ ε_i^2), ε_i = T_ii
  float shear = 0.f;       ///< sqrt(Σ θ_i^2), θ_1 = T_zy + T_yz, ...
  float vorticity = 0.f;   ///< sqrt(Σ ω_i^2), ω_1 = 1/2 (T_zy - T_yz), ...
};

/// Attributes of a gradient tensor with T(i, j) = ∂u_i / ∂x_j.
FlowAttributes flowAttributes(const Mat3f& gradient);

/// @brief Dense res^3 accumulator for one sensor, reused across sensors (clear() is
/// O(active cells)).
class CellField {
 public:
  explicit CellField(int resolution);

  int resolution() const { return res_; }
  /// Linear index of cell (i, j, k), x fastest.
  int index(int i, int j, int k) const { return (k * res_ + j) * res_ + i; }

  /// Resets every touched cell.
  void clear();
  /// Adds one sample velocity to a cell.
  void add(int cell, const Vec3f& velocity);
  /// Computes cell vectors of the active cells from the sums.
  void finalize(FieldMode mode);

  /// Active cells in first-touched order.
  const std::vector<int>& activeCells() const { return active_; }
  bool isActive(int cell) const { return count_[cell] > 0; }
  std::uint32_t count(int cell) const { return count_[cell]; }
  /// Cell vector (valid after finalize, for active cells).
  const Vec3f& vector(int cell) const { return vector_[cell]; }
  /// Directly sets an active cell's vector (analytic tests, external fields).
  void setVector(int cell, const Vec3f& u);

  /// @brief Gradient T(i, j) = ∂u_i / ∂ξ_j at an active cell, with `spacing` the cell
  /// size in ξ units per axis (see the file comment for the empty-cell rule).
  Mat3f gradient(int cell, const Vec3f& spacing) const;

 private:
  int res_;
  std::vector<Vec3d> sum_;
  std::vector<std::uint32_t> count_;
  std::vector<Vec3f> vector_;
  std::vector<int> active_;
};

}  // namespace il::landscape
