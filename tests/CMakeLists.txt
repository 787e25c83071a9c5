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

# The shell tests: SCRIPT runs the built `landscape` and writes into output/OUTPUT. Those
# marked SKIPPABLE need an outside program (Chromium, ParaView, Slurm) and exit 77 where it
# is missing; ctest reports them skipped.
function(il_add_script_test name script output timeout)
  add_test(NAME ${name} COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/${script} $<TARGET_FILE:landscape>
                                ${CMAKE_CURRENT_BINARY_DIR}/output/${output})
  set_tests_properties(${name} PROPERTIES TIMEOUT ${timeout})
  if("SKIPPABLE" IN_LIST ARGN)
    set_tests_properties(${name} PROPERTIES SKIP_RETURN_CODE 77)
  endif()
endfunction()

# The CLI as a user runs it (exit codes, messages, files).
il_add_script_test(cli cli_test.sh cli 300)
# The dataset page rendered in headless Chromium.
il_add_script_test(report_browser report_browser_test.sh report_browser 300 SKIPPABLE)
# Every VTK output and frame collection opened by Debian's ParaView (pvpython).
il_add_script_test(paraview_outputs paraview_test.sh paraview 300 SKIPPABLE)
# The paper's experiments, reduced, with bounds on their numbers (docs/paper_results.md).
il_add_script_test(experiments_reduced experiments_test.sh experiments 600)
# A dataset on a real single-node Slurm cluster the test starts and stops itself
# (docs/cluster.md).
il_add_script_test(slurm_dataset slurm_test.sh slurm 900 SKIPPABLE)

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
