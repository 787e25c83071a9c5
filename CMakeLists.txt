cmake_minimum_required(VERSION 3.21)
project(InteractionLandscapes VERSION 0.5.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
# The static libraries also go into the Python module (a shared object) and into users'
# shared libraries, so they are position independent.
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

# Tests, benchmarks and examples are built when this is the top-level project, and off
# by default under a consumer's add_subdirectory().
option(IL_BUILD_TESTS "Build unit and validation tests" ${PROJECT_IS_TOP_LEVEL})
option(IL_BUILD_BENCHMARKS "Build Google Benchmark programs" ${PROJECT_IS_TOP_LEVEL})
option(IL_BUILD_EXAMPLES "Build the example programs" ${PROJECT_IS_TOP_LEVEL})
option(IL_BUILD_PYTHON "Build the Python module interaction_landscapes (pybind11)" ${PROJECT_IS_TOP_LEVEL})
# By default the code is compiled for the build machine's CPU, as PCL's
# PCL_ENABLE_MARCHNATIVE and SPlisHSPlasH's USE_AVX do: the SPH neighbour search then packs
# its hits with SSSE3 shuffles, and the compiler may use AVX2. Turn it off for binaries
# that must run on other CPUs (packages, clusters of mixed nodes).
option(IL_NATIVE_ARCH "Compile for the build machine's CPU (-march=native)" ON)

include(CheckCXXCompilerFlag)
include(GNUInstallDirs)
# Sanitizer builds (IL_SANITIZE=address;undefined, or thread), docs/testing.md.
include(cmake/sanitizers.cmake)
# The instruction-set flags are usage requirements of every module (il_flags, linked
# PUBLIC): code that includes our headers must be compiled with them too, or Eigen would
# align 32-byte types such as Matrix4f differently (32 bytes with AVX, 16 without) in its
# code and ours, and structs holding them would differ in layout.
#
# An installed package exports the same flags (il::flags), so a consumer's code is laid out
# like ours. "native" is resolved here to the CPU the compiler detects (GCC: -march=znver3,
# say), so that the flags mean the same on the consumer's machine as on ours; the package
# configuration refuses a machine whose CPU lacks the extensions, and il::requireCpuSupport()
# (called by the CLI, the Python module and runPipeline) says so at run time instead of
# dying of an illegal instruction (docs/embedding.md).
add_library(il_flags INTERFACE)
set_target_properties(il_flags PROPERTIES EXPORT_NAME flags)
set(IL_ARCH_FLAGS "")
if(IL_NATIVE_ARCH)
  check_cxx_compiler_flag(-march=native IL_HAVE_MARCH_NATIVE)
  if(IL_HAVE_MARCH_NATIVE)
    set(IL_MARCH native)
    if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
      execute_process(COMMAND ${CMAKE_CXX_COMPILER} -march=native -Q --help=target
                      OUTPUT_VARIABLE IL_TARGET_HELP ERROR_QUIET)
      if(IL_TARGET_HELP MATCHES "-march=[ \t]+([A-Za-z0-9_.-]+)")
        set(IL_MARCH ${CMAKE_MATCH_1})
      endif()
    endif()
    list(APPEND IL_ARCH_FLAGS -march=${IL_MARCH})
    # Without AVX-512: GCC 12 warns throughout Eigen's AVX-512 code (-Wmaybe-uninitialized
    # in its own intrinsics headers), and 512-bit vectors do not pay in these loops.
    check_cxx_compiler_flag(-mno-avx512f IL_HAVE_NO_AVX512)
    if(IL_HAVE_NO_AVX512)
      list(APPEND IL_ARCH_FLAGS -mno-avx512f)
    endif()
  endif()
endif()
target_compile_options(il_flags INTERFACE ${IL_ARCH_FLAGS})
# No fused multiply-add contraction (GCC contracts by default where the CPU has FMA): the
# SPH loops then round the same in native and portable builds.
check_cxx_compiler_flag(-ffp-contract=off IL_HAVE_FP_CONTRACT_OFF)
if(IL_HAVE_FP_CONTRACT_OFF)
  target_compile_options(il_flags INTERFACE -ffp-contract=off)
endif()

# OpenVDB ships its find module (and the TBB/Blosc ones it needs) in its CMake folder.
list(APPEND CMAKE_MODULE_PATH /usr/lib/x86_64-linux-gnu/cmake/OpenVDB /usr/lib/cmake/OpenVDB)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(TBB REQUIRED)
find_package(OpenVDB REQUIRED)
find_package(nanoflann REQUIRED)
find_package(OpenMesh REQUIRED)
find_package(tinyobjloader REQUIRED)
find_package(assimp REQUIRED)
find_package(nlohmann_json 3.9 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(ZLIB REQUIRED)

set(IL_WARNINGS -Wall -Wextra -Wpedantic -Wno-unused-parameter)

# Every header is spelled with the project prefix, `#include "il/sph/solver.h"`, in the
# project and in a consumer's code alike, so that the names cannot collide with a user's own
# `core/` or `scenes/` folders. The module folders stay at the top level of the source
# tree; the build tree gets an include root whose `il/<module>` entries link to them, and
# the install puts the headers under `<prefix>/include/il/<module>/` (docs/embedding.md).
set(IL_MODULES core sph drivers landscape analysis scenes apps)
set(IL_BUILD_INCLUDE_DIR ${PROJECT_BINARY_DIR}/include)
file(MAKE_DIRECTORY ${IL_BUILD_INCLUDE_DIR}/il)
foreach(module ${IL_MODULES})
  file(CREATE_LINK ${PROJECT_SOURCE_DIR}/${module} ${IL_BUILD_INCLUDE_DIR}/il/${module} SYMBOLIC)
endforeach()

# il_add_module(NAME SOURCES... DEPS ...): one static library per top-level module folder,
# il_NAME in the build, il::NAME for users (alias here, exported name when installed).
function(il_add_module name)
  cmake_parse_arguments(ARG "" "" "SOURCES;PUBLIC_DEPS;PRIVATE_DEPS" ${ARGN})
  add_library(il_${name} STATIC ${ARG_SOURCES})
  add_library(il::${name} ALIAS il_${name})
  set_target_properties(il_${name} PROPERTIES EXPORT_NAME ${name})
  target_include_directories(il_${name} PUBLIC $<BUILD_INTERFACE:${IL_BUILD_INCLUDE_DIR}>
                                               $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  target_compile_options(il_${name} PRIVATE ${IL_WARNINGS})
  target_link_libraries(il_${name} PUBLIC il_flags ${ARG_PUBLIC_DEPS} PRIVATE ${ARG_PRIVATE_DEPS})
endfunction()

add_subdirectory(core)
add_subdirectory(sph)
add_subdirectory(drivers)
add_subdirectory(landscape)
add_subdirectory(analysis)
add_subdirectory(scenes)
add_subdirectory(apps)

# Umbrella target: every module (il::interaction_landscapes for users).
add_library(il_all INTERFACE)
add_library(il::interaction_landscapes ALIAS il_all)
set_target_properties(il_all PROPERTIES EXPORT_NAME interaction_landscapes)
target_link_libraries(il_all INTERFACE il_core il_sph il_drivers il_landscape il_analysis il_scenes
                                       il_apps)

include(cmake/install.cmake)

if(IL_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(IL_BUILD_EXAMPLES)
  add_subdirectory(examples)
endif()
if(IL_BUILD_PYTHON)
  add_subdirectory(python)
endif()
