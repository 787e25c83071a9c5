cmake_minimum_required(VERSION 3.20)
project(InteractionLandscapes VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(IL_BUILD_TESTS "Build unit and validation tests" ON)
option(IL_BUILD_BENCHMARKS "Build Google Benchmark programs" ON)
option(IL_BUILD_EXAMPLES "Build the example programs" ON)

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

# il_add_module(NAME SOURCES... DEPS ...): one static library per top-level module folder.
function(il_add_module name)
  cmake_parse_arguments(ARG "" "" "SOURCES;PUBLIC_DEPS;PRIVATE_DEPS" ${ARGN})
  add_library(il_${name} STATIC ${ARG_SOURCES})
  add_library(il::${name} ALIAS il_${name})
  target_include_directories(il_${name} PUBLIC ${PROJECT_SOURCE_DIR})
  target_compile_options(il_${name} PRIVATE ${IL_WARNINGS})
  target_link_libraries(il_${name} PUBLIC ${ARG_PUBLIC_DEPS} PRIVATE ${ARG_PRIVATE_DEPS})
endfunction()

add_subdirectory(core)
add_subdirectory(drivers)
add_subdirectory(landscape)
add_subdirectory(scenes)
add_subdirectory(apps)

if(IL_BUILD_EXAMPLES)
  add_subdirectory(examples)
endif()
if(IL_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
