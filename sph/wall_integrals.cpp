#include "il/sph/wall_integrals.h"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace il::sph {

namespace {

constexpr int kIntervals = 1024;  // table intervals over s in [-h, h]
constexpr int kSlicesPerInterval = 4;
constexpr int kRadialSteps = 512;  // Simpson intervals (even) of each slice's integral

// Simpson's rule for f over [a, b].
template <class F>
double simpson(F f, double a, double b) {
  if (!(b > a)) return 0;
  const double step = (b - a) / kRadialSteps;
  double sum = f(a) + f(b);
  for (int k = 1; k < kRadialSteps; ++k) sum += (k % 2 ? 4 : 2) * f(a + k * step);
  return sum * step / 3;
}

}  // namespace

WallIntegrals::WallIntegrals(const Kernel& kernel, float spacing)
    : h_(kernel.supportRadius()), scale_(float(kIntervals / (2.0 * kernel.supportRadius()))) {
  const double h = h_, eps = 0.01 * h * h, pi = std::numbers::pi;
  // The particle at the origin, the solid below the plane z = -s. Per slice z of the
  // support (rho the distance from the axis, t = sqrt(rho^2 + z^2), rho d rho = t dt):
  // its share of W, of gradScale u u^T / (|u|^2 + eps) (normal z^2 and tangential rho^2 / 2
  // parts) and its area.
  const int slices = kIntervals * kSlicesPerInterval;
  const double dz = 2 * h / slices;
  std::vector<double> w(slices + 1), nn(slices + 1), tt(slices + 1), area(slices + 1);
  for (int k = 0; k <= slices; ++k) {
    const double z = -h + k * dz, az = std::abs(z);
    w[k] = 2 * pi * simpson([&](double t) { return double(kernel.W(float(t))) * t; }, az, h);
    const auto g = [&](double t) { return double(kernel.gradScale(float(t))) * t / (t * t + eps); };
    nn[k] = 2 * pi * z * z * simpson(g, az, h);
    tt[k] = pi * simpson([&](double t) { return g(t) * (t * t - z * z); }, az, h);
    area[k] = pi * std::max(0.0, h * h - z * z);
  }
  // Cumulative trapezoid from the bottom of the support up to z = -s.
  for (auto* t : {&density_, &slope_, &count_, &frictionNormal_, &frictionTangential_})
    t->assign(kIntervals + 1, 0.f);
  double cw = 0, cn = 0, ct = 0, ca = 0;
  const double perSite = 1.0 / (double(spacing) * spacing * spacing);
  for (int k = 0; k <= slices; ++k) {
    if (k > 0) {
      cw += 0.5 * dz * (w[k - 1] + w[k]);
      cn += 0.5 * dz * (nn[k - 1] + nn[k]);
      ct += 0.5 * dz * (tt[k - 1] + tt[k]);
      ca += 0.5 * dz * (area[k - 1] + area[k]);
    }
    if (k % kSlicesPerInterval) continue;
    // z = -h + k dz is the plane of s = -z: table entry (s + h) scale.
    const int j = kIntervals - k / kSlicesPerInterval;
    density_[j] = float(cw);
    slope_[j] = float(w[k]);
    count_[j] = float(ca * perSite);
    frictionNormal_[j] = float(cn);
    frictionTangential_[j] = float(ct);
  }
}

float WallIntegrals::lookup(const std::vector<float>& table, float s) const {
  // Beyond the support the half-space covers the whole ball (s <= -h) or none of it.
  // fmax/fmin, not clamp: a NaN lands on an end of the table instead of indexing with it.
  const float u = std::fmin(std::fmax((s + h_) * scale_, 0.f), float(kIntervals));
  const int j = std::min(int(u), kIntervals - 1);
  const float f = u - float(j);
  return table[j] + f * (table[j + 1] - table[j]);
}

}  // namespace il::sph
