#pragma once
/// @file
/// @brief Which instruction-set extensions a build was compiled for, and whether this CPU
/// has them: a package built for one CPU refuses another with a clear error instead of
/// dying of an illegal instruction (docs/embedding.md).

#include <string>

namespace il {

/// @brief The x86 extensions enabled in the translation unit that expands this macro, plus
/// Eigen's static alignment, as a space-separated list ("sse2 ... avx2 fma eigen_align=32").
///
/// Defined as a macro so that it expands in the caller's compilation: a consumer compiled
/// with flags other than the library's gets a different string (compare with
/// libraryCpuFeatures()); consistent flags are what keep Eigen types laid out alike.
#define IL_TRANSLATION_UNIT_CPU_FEATURES()                                                 \
  (std::string(IL_DETAIL_FEATURE_SSE2 IL_DETAIL_FEATURE_SSSE3 IL_DETAIL_FEATURE_SSE41      \
                   IL_DETAIL_FEATURE_SSE42 IL_DETAIL_FEATURE_POPCNT IL_DETAIL_FEATURE_AVX  \
                       IL_DETAIL_FEATURE_AVX2 IL_DETAIL_FEATURE_FMA IL_DETAIL_FEATURE_BMI2 \
                           IL_DETAIL_FEATURE_F16C IL_DETAIL_FEATURE_AVX512F) +             \
   "eigen_align=" + std::to_string(IL_DETAIL_EIGEN_ALIGN))

/// The same list as the library itself was compiled with.
std::string libraryCpuFeatures();

/// @brief The first extension the library was compiled for that this CPU lacks, or nullptr
/// when it has them all. Compiled for the baseline x86-64 instruction set, so it runs on
/// any x86-64 CPU (and always returns nullptr elsewhere).
const char* missingCpuFeature() noexcept;

/// @brief Throws RuntimeFailure when missingCpuFeature() names one: the message says which
/// extension is missing, what the library was built for, and to rebuild it with
/// -DIL_NATIVE_ARCH=OFF. Cheap; call it first thing in a program that links the library.
void requireCpuSupport();

/// The message requireCpuSupport() throws when `missing` is absent (exposed for tests).
std::string cpuSupportMessage(const char* missing);

}  // namespace il

// Feature names, one macro each so that the list above stays in one place.
#if defined(__SSE2__)
#define IL_DETAIL_FEATURE_SSE2 "sse2 "
#else
#define IL_DETAIL_FEATURE_SSE2 ""
#endif
#if defined(__SSSE3__)
#define IL_DETAIL_FEATURE_SSSE3 "ssse3 "
#else
#define IL_DETAIL_FEATURE_SSSE3 ""
#endif
#if defined(__SSE4_1__)
#define IL_DETAIL_FEATURE_SSE41 "sse4.1 "
#else
#define IL_DETAIL_FEATURE_SSE41 ""
#endif
#if defined(__SSE4_2__)
#define IL_DETAIL_FEATURE_SSE42 "sse4.2 "
#else
#define IL_DETAIL_FEATURE_SSE42 ""
#endif
#if defined(__POPCNT__)
#define IL_DETAIL_FEATURE_POPCNT "popcnt "
#else
#define IL_DETAIL_FEATURE_POPCNT ""
#endif
#if defined(__AVX__)
#define IL_DETAIL_FEATURE_AVX "avx "
#else
#define IL_DETAIL_FEATURE_AVX ""
#endif
#if defined(__AVX2__)
#define IL_DETAIL_FEATURE_AVX2 "avx2 "
#else
#define IL_DETAIL_FEATURE_AVX2 ""
#endif
#if defined(__FMA__)
#define IL_DETAIL_FEATURE_FMA "fma "
#else
#define IL_DETAIL_FEATURE_FMA ""
#endif
#if defined(__BMI2__)
#define IL_DETAIL_FEATURE_BMI2 "bmi2 "
#else
#define IL_DETAIL_FEATURE_BMI2 ""
#endif
#if defined(__F16C__)
#define IL_DETAIL_FEATURE_F16C "f16c "
#else
#define IL_DETAIL_FEATURE_F16C ""
#endif
#if defined(__AVX512F__)
#define IL_DETAIL_FEATURE_AVX512F "avx512f "
#else
#define IL_DETAIL_FEATURE_AVX512F ""
#endif
// Eigen's largest static alignment under these flags (16 with SSE, 32 with AVX, 64 with
// AVX-512), the same rule as Eigen's EIGEN_MAX_STATIC_ALIGN_BYTES when nothing overrides it.
#if defined(EIGEN_MAX_STATIC_ALIGN_BYTES)
#define IL_DETAIL_EIGEN_ALIGN EIGEN_MAX_STATIC_ALIGN_BYTES
#elif defined(__AVX512F__)
#define IL_DETAIL_EIGEN_ALIGN 64
#elif defined(__AVX__)
#define IL_DETAIL_EIGEN_ALIGN 32
#else
#define IL_DETAIL_EIGEN_ALIGN 16
#endif
