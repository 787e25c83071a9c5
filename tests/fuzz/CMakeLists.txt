# libFuzzer targets (docs/testing.md, "Fuzzing"), read by cmake/sanitizers.cmake (a deferred
# include() into the top-level directory) when IL_FUZZ is ON. Every object of the build
# already carries -fsanitize=fuzzer-no-link,address,undefined; the targets alone link
# libFuzzer's main (-fsanitize=fuzzer).
#
# One program per *_fuzz.cpp, named like the file (obj_fuzz, scene_fuzz, ...), in
# <build>/fuzz/; its seed corpus is corpus/<name without _fuzz>/ and its dictionary, if any,
# <name without _fuzz>.dict. `cmake --build <dir> --target il_fuzzers` builds them all and
# the modules they need, nothing else.
file(GLOB IL_FUZZ_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_LIST_DIR}/*_fuzz.cpp)
add_custom_target(il_fuzzers)
foreach(src ${IL_FUZZ_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_compile_options(${name} PRIVATE ${IL_WARNINGS})
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  target_link_libraries(${name} PRIVATE il::scenes ZLIB::ZLIB)
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/fuzz)
  add_dependencies(il_fuzzers ${name})
endforeach()
