#include "il/core/cpu_features.h"

#include <Eigen/Core>  // so that the library's EIGEN_MAX_STATIC_ALIGN_BYTES is what counts

#include "il/core/error.h"

namespace il {

std::string libraryCpuFeatures() {
  return IL_TRANSLATION_UNIT_CPU_FEATURES();
}

#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
// Baseline code only: this is what runs on a CPU that may lack everything else. Each check
// names the extension literally, as __builtin_cpu_supports requires.
__attribute__((target("arch=x86-64"))) const char* missingCpuFeature() noexcept {
  __builtin_cpu_init();
#if defined(__SSSE3__)
  if (!__builtin_cpu_supports("ssse3")) return "ssse3";
#endif
#if defined(__SSE4_1__)
  if (!__builtin_cpu_supports("sse4.1")) return "sse4.1";
#endif
#if defined(__SSE4_2__)
  if (!__builtin_cpu_supports("sse4.2")) return "sse4.2";
#endif
#if defined(__POPCNT__)
  if (!__builtin_cpu_supports("popcnt")) return "popcnt";
#endif
#if defined(__AVX__)
  if (!__builtin_cpu_supports("avx")) return "avx";
#endif
#if defined(__AVX2__)
  if (!__builtin_cpu_supports("avx2")) return "avx2";
#endif
#if defined(__FMA__)
  if (!__builtin_cpu_supports("fma")) return "fma";
#endif
#if defined(__BMI2__)
  if (!__builtin_cpu_supports("bmi2")) return "bmi2";
#endif
#if defined(__AVX512F__)
  if (!__builtin_cpu_supports("avx512f")) return "avx512f";
#endif
  return nullptr;
}
#else
const char* missingCpuFeature() noexcept {
  return nullptr;
}
#endif

std::string cpuSupportMessage(const char* missing) {
  return std::string("this CPU lacks ") + missing +
         ", which the interaction-landscapes library was compiled for (" + libraryCpuFeatures() +
         "); rebuild it on this machine, or with -DIL_NATIVE_ARCH=OFF for any x86-64 CPU";
}

void requireCpuSupport() {
  if (const char* missing = missingCpuFeature()) throw RuntimeFailure(cpuSupportMessage(missing));
}

}  // namespace il
