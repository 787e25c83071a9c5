# A project that takes the library in with add_subdirectory and links the signature
# pipeline alone (il::landscape): tests, benchmarks, examples and the Python module must be
# off by default there, and only what il::landscape needs is built.
#   cmake -S tests/consumer_subdir -B B -DIL_SOURCE_DIR=<repository>
cmake_minimum_required(VERSION 3.21)
project(SubdirConsumer LANGUAGES CXX)

add_subdirectory(${IL_SOURCE_DIR} interaction_landscapes)
foreach(option IL_BUILD_TESTS IL_BUILD_BENCHMARKS IL_BUILD_EXAMPLES IL_BUILD_PYTHON)
  if(${option})
    message(FATAL_ERROR "${option} is ON under add_subdirectory")
  endif()
endforeach()
foreach(target cpu_features_test sph_bench example_embed_pipeline)
  if(TARGET ${target})
    message(FATAL_ERROR "target ${target} exists under add_subdirectory")
  endif()
endforeach()

add_executable(signatures_only main.cpp)
target_compile_features(signatures_only PRIVATE cxx_std_20)
target_link_libraries(signatures_only PRIVATE il::landscape)
