# Sanitizer and fuzzing builds (docs/testing.md). Included by the top-level CMakeLists.txt
# before any target exists, so that the flags set here reach every library, test, example
# and tool of the build (add_compile_options / add_link_options are directory properties
# that subdirectories inherit).
#
#   IL_SANITIZE  ""                  normal build (default)
#                "address;undefined" AddressSanitizer + UndefinedBehaviorSanitizer (GCC or clang)
#                "thread"            ThreadSanitizer (cannot be combined with address)
#   IL_FUZZ      ON                  libFuzzer targets of tests/fuzz (clang only), with
#                                    ASan + UBSan; the targets build into <build>/fuzz/.
#
# Use CMAKE_BUILD_TYPE=RelWithDebInfo: in sanitizer and fuzz builds this build type means
# "-O1 -g" (readable stacks at a third of -O0's run time, as the sanitizers' own manuals
# recommend) and it keeps assert() and Eigen's index checks on (no -DNDEBUG): an
# out-of-range index into a fixed-size Eigen vector stays inside the object, where ASan
# cannot see it, so those checks are part of what these builds test. -march=native (the
# IL_NATIVE_ARCH default) stays on: the hand-vectorised SPH paths are tested as shipped.

set(IL_SANITIZE "" CACHE STRING
    "Sanitizers for every target: empty, 'address;undefined', 'address', 'undefined' or 'thread'")
set_property(CACHE IL_SANITIZE PROPERTY STRINGS "" "address;undefined" "address" "undefined" "thread")
option(IL_FUZZ "Build the libFuzzer targets of tests/fuzz (clang; implies ASan + UBSan)" OFF)

foreach(sanitizer IN LISTS IL_SANITIZE)
  if(NOT sanitizer MATCHES "^(address|undefined|thread)$")
    message(FATAL_ERROR "IL_SANITIZE: unknown sanitizer '${sanitizer}' (address, undefined, thread)")
  endif()
endforeach()
if("thread" IN_LIST IL_SANITIZE AND "address" IN_LIST IL_SANITIZE)
  message(FATAL_ERROR "IL_SANITIZE: 'thread' cannot be combined with 'address'")
endif()
if(IL_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "IL_FUZZ needs clang (libFuzzer): configure with CXX=clang++")
  endif()
  if(IL_SANITIZE AND NOT IL_SANITIZE STREQUAL "address;undefined")
    message(FATAL_ERROR "IL_FUZZ builds with address;undefined; leave IL_SANITIZE empty")
  endif()
endif()

set(IL_SANITIZER_FLAGS "")
if(IL_FUZZ)
  # Every object gets libFuzzer's coverage instrumentation without its main(); the fuzz
  # targets alone link -fsanitize=fuzzer (tests/fuzz/CMakeLists.txt).
  list(APPEND IL_SANITIZER_FLAGS -fsanitize=fuzzer-no-link,address,undefined)
elseif(IL_SANITIZE)
  list(JOIN IL_SANITIZE "," IL_SANITIZE_JOINED)
  list(APPEND IL_SANITIZER_FLAGS -fsanitize=${IL_SANITIZE_JOINED})
  # GCC leaves float-to-integer overflow out of its "undefined" group (clang has it in):
  # a huge or NaN number from a hostile file cast to an index is exactly what we look for.
  if("undefined" IN_LIST IL_SANITIZE AND CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
    list(APPEND IL_SANITIZER_FLAGS -fsanitize=float-cast-overflow)
  endif()
endif()

if(IL_SANITIZER_FLAGS)
  # Frame pointers for the sanitizers' fast unwinder; undefined behaviour aborts the program
  # (a test then fails) instead of printing a line that nobody reads.
  list(APPEND IL_SANITIZER_FLAGS -fno-omit-frame-pointer)
  if(IL_FUZZ OR "undefined" IN_LIST IL_SANITIZE)
    list(APPEND IL_SANITIZER_FLAGS -fno-sanitize-recover=undefined)
  endif()
  add_compile_options(${IL_SANITIZER_FLAGS})
  add_link_options(${IL_SANITIZER_FLAGS})
  # A normal (non-cache) variable shadows the cache entry for this project only.
  set(CMAKE_CXX_FLAGS_RELWITHDEBINFO "-O1 -g")
  message(STATUS "Sanitizer build: ${IL_SANITIZER_FLAGS}")
endif()

if(IL_FUZZ)
  # The fuzz targets link the modules, which do not exist yet here: read tests/fuzz's list
  # once the top-level CMakeLists.txt has been read to the end. CMake refuses
  # add_subdirectory() in deferred calls ("Subdirectories may not be created during deferred
  # execution"), so the list is include()d into the top-level directory; it is written to
  # work either way, and its programs go to <build>/fuzz/.
  cmake_language(DEFER DIRECTORY ${PROJECT_SOURCE_DIR} CALL include
                 ${PROJECT_SOURCE_DIR}/tests/fuzz/CMakeLists.txt)
endif()
