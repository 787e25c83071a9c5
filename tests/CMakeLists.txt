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

if(IL_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()

# The CLI as a user runs it (exit codes, messages, files); see tests/cli_test.sh.
add_test(NAME cli COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli_test.sh $<TARGET_FILE:landscape>
                          ${CMAKE_CURRENT_BINARY_DIR}/output/cli)
set_tests_properties(cli PROPERTIES TIMEOUT 300)
