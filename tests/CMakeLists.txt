find_package(GTest REQUIRED)
include(GoogleTest)

# One executable per *_test.cpp so that a failing build or crash stays local to one file.
file(GLOB IL_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
foreach(src ${IL_TEST_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_compile_options(${name} PRIVATE ${IL_WARNINGS})
  target_link_libraries(${name} PRIVATE il::scenes GTest::gtest_main GTest::gmock)
  target_compile_definitions(${name} PRIVATE
    IL_SOURCE_DIR="${PROJECT_SOURCE_DIR}" IL_TEST_OUTPUT_DIR="${CMAKE_CURRENT_BINARY_DIR}/output")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
  # Tests named *_cli_test run the built `landscape` binary.
  if(name MATCHES "_cli_test$")
    add_dependencies(${name} landscape)
    target_compile_definitions(${name} PRIVATE IL_LANDSCAPE_BIN="$<TARGET_FILE:landscape>")
  endif()
endforeach()

# The PNG test reads files back with zlib itself.
target_link_libraries(preview_test PRIVATE ZLIB::ZLIB)

# A native build compiles only the fastest of the neighbour search's hand-vectorised paths;
# the same tests run against the others: plain C++ (CPUs without SSE) and, on x86-64, the
# SSE2 path of baseline builds.
set(IL_GRID_VARIANTS scalar)
if(CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64|amd64")
  list(APPEND IL_GRID_VARIANTS sse2)
endif()
foreach(variant ${IL_GRID_VARIANTS})
  set(name sph_neighbor_grid_${variant}_test)
  add_executable(${name} sph_neighbor_grid_test.cpp ${PROJECT_SOURCE_DIR}/sph/neighbor_grid.cpp
                         ${PROJECT_SOURCE_DIR}/core/error.cpp)
  target_include_directories(${name} PRIVATE ${IL_BUILD_INCLUDE_DIR} ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_options(${name} PRIVATE ${IL_WARNINGS})
  # Only error.cpp and header parts of core are used, so il::core (and with it il_flags) is
  # not linked: the SSE2 variant gets baseline flags alone.
  if(variant STREQUAL "scalar")
    target_compile_definitions(${name} PRIVATE IL_NO_SIMD)
    target_link_libraries(${name} PRIVATE il_flags)
  else()
    target_compile_options(${name} PRIVATE -march=x86-64 -mtune=generic -ffp-contract=off)
  endif()
  target_link_libraries(${name} PRIVATE Eigen3::Eigen TBB::tbb GTest::gtest_main)
  gtest_discover_tests(${name} TEST_PREFIX "${variant}." DISCOVERY_TIMEOUT 60)
endforeach()

if(IL_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()

# The CLI as a user runs it (exit codes, messages, files); see tests/cli_test.sh.
add_test(NAME cli COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli_test.sh $<TARGET_FILE:landscape>
                          ${CMAKE_CURRENT_BINARY_DIR}/output/cli)
set_tests_properties(cli PROPERTIES TIMEOUT 300)

# The dataset page rendered in headless Chromium (skipped, exit 77, where there is none).
add_test(NAME report_browser
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/report_browser_test.sh $<TARGET_FILE:landscape>
                 ${CMAKE_CURRENT_BINARY_DIR}/output/report_browser)
set_tests_properties(report_browser PROPERTIES TIMEOUT 300 SKIP_RETURN_CODE 77)

# Every VTK output and frame collection opened by Debian's ParaView (pvpython; skipped, exit
# 77, where there is none).
add_test(NAME paraview_outputs
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/paraview_test.sh $<TARGET_FILE:landscape>
                 ${CMAKE_CURRENT_BINARY_DIR}/output/paraview)
set_tests_properties(paraview_outputs PROPERTIES TIMEOUT 300 SKIP_RETURN_CODE 77)

# The paper's experiments, reduced, with bounds on their numbers (docs/paper_results.md).
add_test(NAME experiments_reduced
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/experiments_test.sh $<TARGET_FILE:landscape>
                 ${CMAKE_CURRENT_BINARY_DIR}/output/experiments)
set_tests_properties(experiments_reduced PROPERTIES TIMEOUT 600)

# A dataset on a real single-node Slurm cluster the test starts and stops itself (skipped,
# exit 77, where Slurm cannot run); docs/cluster.md.
add_test(NAME slurm_dataset
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/slurm_test.sh $<TARGET_FILE:landscape>
                 ${CMAKE_CURRENT_BINARY_DIR}/output/slurm)
set_tests_properties(slurm_dataset PROPERTIES TIMEOUT 900 SKIP_RETURN_CODE 77)

# Consumers of the library as users build them (docs/embedding.md): examples/consumer
# against the installed package, and an add_subdirectory() project that links il::landscape
# alone (it builds core and landscape again in its own tree: a few minutes).
add_test(NAME consumer_installed
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/consumer_test.sh ${PROJECT_BINARY_DIR}
                 ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/output/consumer)
set_tests_properties(consumer_installed PROPERTIES TIMEOUT 900 LABELS consumer)
add_test(NAME consumer_subdirectory
         COMMAND sh -c "cmake -S ${CMAKE_CURRENT_SOURCE_DIR}/consumer_subdir -B ${CMAKE_CURRENT_BINARY_DIR}/output/consumer_subdir -G Ninja -DCMAKE_BUILD_TYPE=Release -DIL_SOURCE_DIR=${PROJECT_SOURCE_DIR} > /dev/null && cmake --build ${CMAKE_CURRENT_BINARY_DIR}/output/consumer_subdir --target signatures_only -j 2 > /dev/null && ${CMAKE_CURRENT_BINARY_DIR}/output/consumer_subdir/signatures_only")
set_tests_properties(consumer_subdirectory PROPERTIES TIMEOUT 1500 LABELS consumer)
