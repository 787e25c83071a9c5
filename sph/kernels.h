#pragma once
/// @file
/// @brief SPH smoothing kernels in 3D, each carrying its support radius.
///
/// Both kernels are written in terms of the support radius h (W = 0 for |r| >= h), the
/// SPlisHSPlasH convention, so that `support_factor * particle_radius` is h directly.

#include <cmath>
#include <numbers>
#include <string>
#include <string_view>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

#include "il/core/types.h"

namespace il::sph {

/// @brief Cubic spline kernel (Monaghan 1992) with compact support h, 3D normalisation
/// 8/(pi h^3) as in SPlisHSPlasH.
class CubicSplineKernel {
 public:
  /// @param supportRadiusMetres h > 0.
  explicit CubicSplineKernel(float supportRadiusMetres)
      : h_(supportRadiusMetres),
        k_(static_cast<float>(8.0 / (std::numbers::pi * double(h_) * h_ * h_))),
        l_(static_cast<float>(48.0 / (std::numbers::pi * double(h_) * h_ * h_))) {}

  float supportRadius() const { return h_; }

  /// Kernel value at distance r (metres), units 1/m^3.
  float W(float r) const {
    const float q = r / h_;
    if (q >= 1.f) return 0.f;
    if (q <= 0.5f) return k_ * (6.f * q * q * (q - 1.f) + 1.f);
    const float f = 1.f - q;
    return k_ * 2.f * f * f * f;
  }
  float W(const Vec3f& r) const { return W(r.norm()); }
  float W0() const { return k_; }

  /// Gradient with respect to x_i of W(x_i - x_j), r = x_i - x_j; units 1/m^4.
  Vec3f gradW(const Vec3f& r) const { return gradW(r, r.norm()); }
  /// gradW with |r| already known (saves the square root when W is evaluated too).
  Vec3f gradW(const Vec3f& r, float rl) const { return gradScale(rl) * r; }
  /// The scalar f(|r|) with gradW(r) = f r exactly (bit for bit), units 1/m^5: solvers
  /// store it per pair instead of the 3-vector and rebuild gradW from the positions.
  /// (Division-free forms, q = r * (1/h) and (l/h^2) (3q - 2), were tried: they change
  /// the last bit of the kernel values, and the DFSPH hydrostatic validation sits so close
  /// to its 5 % bound that such a perturbation alone moved it from 4.96 % to 6.1 %.)
  float gradScale(float rl) const {
    const float q = rl / h_;
    // At r = 0 the gradient is zero by symmetry; dividing by rl there would give NaN.
    if (q >= 1.f || rl < 1e-9f) return 0.f;
    const float s = q <= 0.5f ? l_ * q * (3.f * q - 2.f) : -l_ * (1.f - q) * (1.f - q);
    return s / (rl * h_);
  }

  /// For k in [0, n): rl = sqrt(d2[k]), w[k] = W(rl), g[k] = gradScale(rl), bit for bit
  /// (the same operations in the same order, four pairs at a time where SSE2 is there).
  void evalSquared(const float* d2, float* w, float* g, std::size_t n) const {
    std::size_t k = 0;
#if defined(__SSE2__)
    const __m128 h = _mm_set1_ps(h_), kk = _mm_set1_ps(k_), l = _mm_set1_ps(l_),
                 nl = _mm_set1_ps(-l_), one = _mm_set1_ps(1.f), half = _mm_set1_ps(0.5f),
                 six = _mm_set1_ps(6.f), two = _mm_set1_ps(2.f), three = _mm_set1_ps(3.f),
                 eps = _mm_set1_ps(1e-9f), k2 = _mm_mul_ps(kk, two);
    for (; k + 4 <= n; k += 4) {
      const __m128 rl = _mm_sqrt_ps(_mm_loadu_ps(d2 + k));
      const __m128 q = _mm_div_ps(rl, h);
      const __m128 ge = _mm_cmpge_ps(q, one), le = _mm_cmple_ps(q, half);
      const __m128 f = _mm_sub_ps(one, q);
      // W
      const __m128 wa = _mm_mul_ps(
          kk, _mm_add_ps(_mm_mul_ps(_mm_mul_ps(_mm_mul_ps(six, q), q), _mm_sub_ps(q, one)), one));
      const __m128 wb = _mm_mul_ps(_mm_mul_ps(_mm_mul_ps(k2, f), f), f);
      __m128 wv = _mm_or_ps(_mm_and_ps(le, wa), _mm_andnot_ps(le, wb));
      wv = _mm_andnot_ps(ge, wv);
      _mm_storeu_ps(w + k, wv);
      // gradScale
      const __m128 sa = _mm_mul_ps(_mm_mul_ps(l, q), _mm_sub_ps(_mm_mul_ps(three, q), two));
      const __m128 sb = _mm_mul_ps(_mm_mul_ps(nl, f), f);
      const __m128 sv = _mm_or_ps(_mm_and_ps(le, sa), _mm_andnot_ps(le, sb));
      __m128 gv = _mm_div_ps(sv, _mm_mul_ps(rl, h));
      gv = _mm_andnot_ps(_mm_or_ps(ge, _mm_cmplt_ps(rl, eps)), gv);
      _mm_storeu_ps(g + k, gv);
    }
#endif
    for (; k < n; ++k) {
      const float rl = std::sqrt(d2[k]);
      w[k] = W(rl);
      g[k] = gradScale(rl);
    }
  }

 private:
  float h_, k_, l_;
};

/// @brief Wendland C2 kernel (Wendland 1995; Dehnen & Aly 2012 for SPH) with compact
/// support h: W = 21/(2 pi h^3) (1-q)^4 (1+4q).
class WendlandC2Kernel {
 public:
  explicit WendlandC2Kernel(float supportRadiusMetres)
      : h_(supportRadiusMetres),
        c_(static_cast<float>(21.0 / (2.0 * std::numbers::pi * double(h_) * h_ * h_))),
        g_(static_cast<float>(-210.0 / (std::numbers::pi * std::pow(double(h_), 5)))) {}

  float supportRadius() const { return h_; }

  float W(float r) const {
    const float q = r / h_;
    if (q >= 1.f) return 0.f;
    const float f = 1.f - q;
    const float f2 = f * f;
    return c_ * f2 * f2 * (1.f + 4.f * q);
  }
  float W(const Vec3f& r) const { return W(r.norm()); }
  float W0() const { return c_; }

  /// dW/dr r/|r| = -210/(pi h^5) (1-q)^3 r: smooth at r = 0, no division needed.
  Vec3f gradW(const Vec3f& r) const { return gradW(r, r.norm()); }
  /// gradW with |r| already known (saves the square root when W is evaluated too).
  Vec3f gradW(const Vec3f& r, float rl) const { return gradScale(rl) * r; }
  /// The scalar f(|r|) with gradW(r) = f r exactly, units 1/m^5.
  float gradScale(float rl) const {
    const float q = rl / h_;
    if (q >= 1.f) return 0.f;
    const float f = 1.f - q;
    return g_ * f * f * f;
  }

 private:
  float h_, c_, g_;
};

/// @brief A kernel chosen by name at run time ("cubic_spline" or "wendland_c2").
///
/// The switch costs one predictable branch; the solver evaluates kernels once per
/// neighbour pair per step and stores W and gradScale, so this is not on the iteration path.
class Kernel {
 public:
  enum class Type { CubicSpline, WendlandC2 };

  /// @throw ConfigError for an unknown name (message names `path`).
  Kernel(std::string_view name, float supportRadiusMetres, const std::string& path = "/kernel");

  /// Names accepted by the constructor.
  static bool isKnown(std::string_view name);

  Type type() const { return type_; }
  float supportRadius() const { return cubic_.supportRadius(); }
  float W(float r) const { return type_ == Type::CubicSpline ? cubic_.W(r) : wendland_.W(r); }
  float W0() const { return type_ == Type::CubicSpline ? cubic_.W0() : wendland_.W0(); }
  Vec3f gradW(const Vec3f& r) const {
    return type_ == Type::CubicSpline ? cubic_.gradW(r) : wendland_.gradW(r);
  }
  /// gradW with |r| already known, the same value as gradW(r).
  Vec3f gradW(const Vec3f& r, float rl) const {
    return type_ == Type::CubicSpline ? cubic_.gradW(r, rl) : wendland_.gradW(r, rl);
  }
  /// For k in [0, n): w[k] = W(sqrt(d2[k])), g[k] = gradScale(sqrt(d2[k])), bit for bit.
  void evalSquared(const float* d2, float* w, float* g, std::size_t n) const {
    if (type_ == Type::CubicSpline) return cubic_.evalSquared(d2, w, g, n);
    for (std::size_t k = 0; k < n; ++k) {
      const float rl = std::sqrt(d2[k]);
      w[k] = wendland_.W(rl);
      g[k] = wendland_.gradScale(rl);
    }
  }
  /// f(|r|) with gradW(r) = f r bit for bit (1/m^5), see CubicSplineKernel::gradScale.
  float gradScale(float rl) const {
    return type_ == Type::CubicSpline ? cubic_.gradScale(rl) : wendland_.gradScale(rl);
  }

 private:
  Type type_;
  CubicSplineKernel cubic_;
  WendlandC2Kernel wendland_;
};

}  // namespace il::sph
