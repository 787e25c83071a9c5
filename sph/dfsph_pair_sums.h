#pragma once
/// @file
/// @brief The two fluid-fluid pair sums of the DFSPH iterations, portable and AVX2.
///
/// Internal to il::sph (used by PressureSolverDFSPH, tested in sph_dfsph_pair_sums_test).
/// Each sum runs over one particle's CSR neighbour range [begin, end) in two accumulators:
/// the even-numbered pairs of the range into one, the odd ones into the other, added at the
/// end. One accumulator would chain every pair's add behind the previous one, which bounds
/// these loops more than memory does; the split is fixed by the list, so the result does
/// not depend on the thread count.
///
/// The AVX2 versions hold the two accumulators in the halves of one 256-bit register and
/// compute eight pairs' scalar coefficients at once (gathers), with the same operations in
/// the same order per lane: their results equal the portable ones bit for bit.

#include <cstdint>

#include <Eigen/Core>

#if defined(__AVX2__) && !defined(IL_NO_SIMD)
#define IL_DFSPH_AVX2 1
#include <immintrin.h>
#else
#define IL_DFSPH_AVX2 0
#endif

namespace il::sph::detail {

using Vec4f = Eigen::Vector4f;

/// Per-pair and per-particle arrays of one step (fluid-fluid pairs only).
struct DfsphPairArrays {
  const std::uint32_t* indices;  ///< neighbour j of pair k
  const float* gradScale;        ///< gradW_ij = gradScale_k (x_i - x_j), 1/m^5
  const float* volumes;          ///< V_j, m^3
  const Vec4f* x;                ///< positions padded to (x, y, z, 0), m
  const Vec4f* v;                ///< velocities padded to (x, y, z, 0), m/s
};

/// sum of term(k) over [begin, end): even k into one accumulator, odd k into the other.
template <class Term>
inline Vec4f sumInTwoChains(std::uint32_t begin, std::uint32_t end, Term term) {
  Vec4f a0 = Vec4f::Zero(), a1 = Vec4f::Zero();
  std::uint32_t k = begin;
  for (; k + 1 < end; k += 2) {
    a0 += term(k);
    a1 += term(k + 1);
  }
  if (k < end) a0 += term(k);
  return a0 + a1;
}

// The scalar coefficients of pair k (the AVX2 versions compute the same per lane).
inline float densityRateCoefficient(const DfsphPairArrays& a, std::uint32_t k) {
  return a.volumes[a.indices[k]] * a.gradScale[k];
}
inline float stiffnessCoefficient(const DfsphPairArrays& a, const float* stiffness, std::uint32_t k,
                                  float ki) {
  const std::uint32_t j = a.indices[k];
  return a.volumes[j] * (ki + stiffness[j]) * a.gradScale[k];
}

// The terms of pair k.
inline Vec4f densityRateTerm(const DfsphPairArrays& a, std::uint32_t k, const Vec4f& xi,
                             const Vec4f& vi) {
  const std::uint32_t j = a.indices[k];
  return densityRateCoefficient(a, k) * (vi - a.v[j]).cwiseProduct(xi - a.x[j]);
}
inline Vec4f stiffnessTerm(const DfsphPairArrays& a, const float* stiffness, std::uint32_t k,
                           const Vec4f& xi, float ki) {
  return stiffnessCoefficient(a, stiffness, k, ki) * (xi - a.x[a.indices[k]]);
}

/// sum_k (V_j gs_k) (v_i - v_j) * (x_i - x_j), component-wise: its component sum is the
/// fluid part of the rate of change of the density ratio.
inline Vec4f densityRateSumPortable(const DfsphPairArrays& a, std::uint32_t begin,
                                    std::uint32_t end, const Vec4f& xi, const Vec4f& vi) {
  return sumInTwoChains(begin, end, [&](std::uint32_t k) { return densityRateTerm(a, k, xi, vi); });
}

/// sum_k V_j (k_i + k_j) gs_k (x_i - x_j): the fluid part of the stiffness's velocity change.
inline Vec4f stiffnessSumPortable(const DfsphPairArrays& a, const float* stiffness,
                                  std::uint32_t begin, std::uint32_t end, const Vec4f& xi,
                                  float ki) {
  return sumInTwoChains(begin, end,
                        [&](std::uint32_t k) { return stiffnessTerm(a, stiffness, k, xi, ki); });
}

#if IL_DFSPH_AVX2
namespace avx2 {

// [lo | hi] from two padded vectors.
inline __m256 join(const Vec4f& lo, const Vec4f& hi) {
  return _mm256_insertf128_ps(_mm256_castps128_ps256(_mm_load_ps(lo.data())),
                              _mm_load_ps(hi.data()), 1);
}

// Lanes 2p (x4) and 2p + 1 (x4) of eight coefficients: pair couple p of a group of eight.
inline __m256 couple(__m256 c, int p) {
  return _mm256_permutevar8x32_ps(
      c, _mm256_setr_epi32(2 * p, 2 * p, 2 * p, 2 * p, 2 * p + 1, 2 * p + 1, 2 * p + 1, 2 * p + 1));
}

inline Vec4f finish(__m256 acc, std::uint32_t k, std::uint32_t end, const Vec4f& lastTerm) {
  __m128 lo = _mm256_castps256_ps128(acc);
  const __m128 hi = _mm256_extractf128_ps(acc, 1);
  if (k < end) lo = _mm_add_ps(lo, _mm_load_ps(lastTerm.data()));
  alignas(16) Vec4f out;
  _mm_store_ps(out.data(), _mm_add_ps(lo, hi));
  return out;
}

}  // namespace avx2

/// densityRateSumPortable, eight pairs' coefficients at a time.
inline Vec4f densityRateSumAvx2(const DfsphPairArrays& a, std::uint32_t begin, std::uint32_t end,
                                const Vec4f& xi, const Vec4f& vi) {
  const __m256 xi2 = avx2::join(xi, xi), vi2 = avx2::join(vi, vi);
  __m256 acc = _mm256_setzero_ps();
  const auto add = [&](__m256 c2, std::uint32_t k) {
    const std::uint32_t j0 = a.indices[k], j1 = a.indices[k + 1];
    const __m256 dv = _mm256_sub_ps(vi2, avx2::join(a.v[j0], a.v[j1]));
    const __m256 dx = _mm256_sub_ps(xi2, avx2::join(a.x[j0], a.x[j1]));
    acc = _mm256_add_ps(acc, _mm256_mul_ps(c2, _mm256_mul_ps(dv, dx)));
  };
  std::uint32_t k = begin;
  for (; k + 8 <= end; k += 8) {
    const __m256i j = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(a.indices + k));
    const __m256 c =
        _mm256_mul_ps(_mm256_i32gather_ps(a.volumes, j, 4), _mm256_loadu_ps(a.gradScale + k));
    for (int p = 0; p < 4; ++p) add(avx2::couple(c, p), k + 2 * p);
  }
  for (; k + 1 < end; k += 2) {
    add(_mm256_setr_m128(_mm_set1_ps(densityRateCoefficient(a, k)),
                         _mm_set1_ps(densityRateCoefficient(a, k + 1))),
        k);
  }
  const Vec4f last = k < end ? densityRateTerm(a, k, xi, vi) : Vec4f::Zero();
  return avx2::finish(acc, k, end, last);
}

/// stiffnessSumPortable, eight pairs' coefficients at a time.
inline Vec4f stiffnessSumAvx2(const DfsphPairArrays& a, const float* stiffness, std::uint32_t begin,
                              std::uint32_t end, const Vec4f& xi, float ki) {
  const __m256 xi2 = avx2::join(xi, xi), ki8 = _mm256_set1_ps(ki);
  __m256 acc = _mm256_setzero_ps();
  const auto add = [&](__m256 c2, std::uint32_t k) {
    const __m256 dx = _mm256_sub_ps(xi2, avx2::join(a.x[a.indices[k]], a.x[a.indices[k + 1]]));
    acc = _mm256_add_ps(acc, _mm256_mul_ps(c2, dx));
  };
  std::uint32_t k = begin;
  for (; k + 8 <= end; k += 8) {
    const __m256i j = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(a.indices + k));
    const __m256 kj = _mm256_add_ps(ki8, _mm256_i32gather_ps(stiffness, j, 4));
    const __m256 c = _mm256_mul_ps(_mm256_mul_ps(_mm256_i32gather_ps(a.volumes, j, 4), kj),
                                   _mm256_loadu_ps(a.gradScale + k));
    for (int p = 0; p < 4; ++p) add(avx2::couple(c, p), k + 2 * p);
  }
  for (; k + 1 < end; k += 2)
    add(_mm256_setr_m128(_mm_set1_ps(stiffnessCoefficient(a, stiffness, k, ki)),
                         _mm_set1_ps(stiffnessCoefficient(a, stiffness, k + 1, ki))),
        k);
  const Vec4f last = k < end ? stiffnessTerm(a, stiffness, k, xi, ki) : Vec4f::Zero();
  return avx2::finish(acc, k, end, last);
}
#endif

/// The fastest version compiled in.
inline Vec4f densityRateSum(const DfsphPairArrays& a, std::uint32_t begin, std::uint32_t end,
                            const Vec4f& xi, const Vec4f& vi) {
#if IL_DFSPH_AVX2
  return densityRateSumAvx2(a, begin, end, xi, vi);
#else
  return densityRateSumPortable(a, begin, end, xi, vi);
#endif
}

/// The fastest version compiled in.
inline Vec4f stiffnessSum(const DfsphPairArrays& a, const float* stiffness, std::uint32_t begin,
                          std::uint32_t end, const Vec4f& xi, float ki) {
#if IL_DFSPH_AVX2
  return stiffnessSumAvx2(a, stiffness, begin, end, xi, ki);
#else
  return stiffnessSumPortable(a, stiffness, begin, end, xi, ki);
#endif
}

}  // namespace il::sph::detail
