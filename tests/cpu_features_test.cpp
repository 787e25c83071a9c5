#include "il/core/cpu_features.h"

#include <gtest/gtest.h>
#include <Eigen/Core>

#include "il/core/error.h"

namespace il {
namespace {

// The tests are compiled with the library's exported flags (il::flags), as a consumer is:
// the two lists must agree, or Eigen types would be laid out differently on each side.
TEST(CpuFeatures, ConsumerCompiledWithTheLibrarysFlagsSeesTheSameExtensions) {
  EXPECT_EQ(IL_TRANSLATION_UNIT_CPU_FEATURES(), libraryCpuFeatures());
  EXPECT_NE(
      libraryCpuFeatures().find("eigen_align=" + std::to_string(EIGEN_MAX_STATIC_ALIGN_BYTES)),
      std::string::npos);
}

TEST(CpuFeatures, TheBuildMachineRunsItsOwnBuild) {
  EXPECT_EQ(missingCpuFeature(), nullptr);
  EXPECT_NO_THROW(requireCpuSupport());
}

TEST(CpuFeatures, MissingExtensionMessageNamesItAndTheWayOut) {
  const std::string m = cpuSupportMessage("avx2");
  EXPECT_NE(m.find("lacks avx2"), std::string::npos);
  EXPECT_NE(m.find(libraryCpuFeatures()), std::string::npos);
  EXPECT_NE(m.find("-DIL_NATIVE_ARCH=OFF"), std::string::npos);
  EXPECT_EQ(m.find('\n'), std::string::npos);
}

}  // namespace
}  // namespace il
