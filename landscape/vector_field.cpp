#include "il/landscape/vector_field.h"

#include <cmath>

namespace il::landscape {

FlowAttributes flowAttributes(const Mat3f& t) {
  FlowAttributes a;
  a.tensor = std::sqrt(0.5f * t.squaredNorm());
  a.dilatation = t.diagonal().norm();
  const Vec3f theta(t(2, 1) + t(1, 2), t(0, 2) + t(2, 0), t(1, 0) + t(0, 1));
  const Vec3f omega(0.5f * (t(2, 1) - t(1, 2)), 0.5f * (t(0, 2) - t(2, 0)),
                    0.5f * (t(1, 0) - t(0, 1)));
  a.shear = theta.norm();
  a.vorticity = omega.norm();
  return a;
}

CellField::CellField(int resolution)
    : res_(resolution),
      sum_(static_cast<std::size_t>(resolution) * resolution * resolution, Vec3d::Zero()),
      count_(sum_.size(), 0),
      vector_(sum_.size(), Vec3f::Zero()) {}

void CellField::clear() {
  for (int c : active_) {
    sum_[c].setZero();
    count_[c] = 0;
    vector_[c].setZero();
  }
  active_.clear();
}

void CellField::add(int cell, const Vec3f& velocity) {
  if (count_[cell]++ == 0) active_.push_back(cell);
  sum_[cell] += velocity.cast<double>();
}

void CellField::finalize(FieldMode mode) {
  for (int c : active_) {
    const double f =
        mode == FieldMode::TimeVariant ? static_cast<double>(count_[c]) : sum_[c].norm();
    vector_[c] = f > 0.0 ? Vec3f((sum_[c] / f).cast<float>()) : Vec3f::Zero();
  }
}

void CellField::setVector(int cell, const Vec3f& u) {
  if (count_[cell] == 0) {
    active_.push_back(cell);
    count_[cell] = 1;
  }
  vector_[cell] = u;
}

Mat3f CellField::gradient(int cell, const Vec3f& spacing) const {
  const int ijk[3] = {cell % res_, (cell / res_) % res_, cell / (res_ * res_)};
  const int stride[3] = {1, res_, res_ * res_};
  Mat3f t = Mat3f::Zero();
  for (int axis = 0; axis < 3; ++axis) {
    const bool hasLo = ijk[axis] > 0 && count_[cell - stride[axis]] > 0;
    const bool hasHi = ijk[axis] < res_ - 1 && count_[cell + stride[axis]] > 0;
    Vec3f d = Vec3f::Zero();
    if (hasLo && hasHi) {
      d = (vector_[cell + stride[axis]] - vector_[cell - stride[axis]]) / (2.f * spacing[axis]);
    } else if (hasHi) {
      d = (vector_[cell + stride[axis]] - vector_[cell]) / spacing[axis];
    } else if (hasLo) {
      d = (vector_[cell] - vector_[cell - stride[axis]]) / spacing[axis];
    }
    t.col(axis) = d;
  }
  return t;
}

}  // namespace il::landscape
