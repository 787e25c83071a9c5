# The Python module interaction_landscapes (pybind11; docs/python.md).
#
# The package is assembled in the build tree as ${PROJECT_BINARY_DIR}/python/
# interaction_landscapes/ (the compiled _core module beside the copied .py files), so that
#   PYTHONPATH=build/python /usr/bin/python3 -c "import interaction_landscapes"
# works without installing. Debian's interpreter and pybind11-dev are the reference setup.

# The interpreter the module is built for. Debian's /usr/bin/python3 unless the user names
# another with -DPython_EXECUTABLE=...: a pyenv or conda python earlier on PATH would
# otherwise be picked up and the module would not import into /usr/bin/python3.
if(NOT DEFINED Python_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "Interpreter the Python module is built for")
endif()
find_package(Python 3.8 COMPONENTS Interpreter Development.Module)
if(NOT Python_FOUND)
  message(FATAL_ERROR "IL_BUILD_PYTHON: no Python 3 interpreter with development headers "
                      "(Debian: apt-get install python3-dev pybind11-dev python3-numpy), or "
                      "configure with -DIL_BUILD_PYTHON=OFF")
endif()
# pybind11 uses the Python found above (FindPython) instead of its legacy search.
set(PYBIND11_FINDPYTHON ON)
find_package(pybind11 2.6 CONFIG)
if(NOT pybind11_FOUND)
  message(FATAL_ERROR "IL_BUILD_PYTHON: pybind11 not found (Debian: apt-get install "
                      "pybind11-dev), or configure with -DIL_BUILD_PYTHON=OFF")
endif()

set(IL_PYTHON_PACKAGE_DIR ${PROJECT_BINARY_DIR}/python/interaction_landscapes)

file(GLOB IL_PYTHON_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
# NO_EXTRAS: no link-time optimisation (the static libraries it links are not LTO objects, so
# it only slows the link on small build machines) and no stripping.
pybind11_add_module(il_python MODULE NO_EXTRAS ${IL_PYTHON_SOURCES})
target_compile_options(il_python PRIVATE ${IL_WARNINGS})
target_compile_definitions(il_python PRIVATE IL_VERSION="${PROJECT_VERSION}")
target_link_libraries(il_python PRIVATE il::scenes il::analysis TBB::tbb
                                        nlohmann_json::nlohmann_json)
set_target_properties(il_python PROPERTIES
  OUTPUT_NAME _core
  LIBRARY_OUTPUT_DIRECTORY ${IL_PYTHON_PACKAGE_DIR})

# The pure-Python part of the package, copied beside the module at build time (a copy, not a
# link, so that the build tree imports like the installed package).
file(GLOB IL_PYTHON_FILES CONFIGURE_DEPENDS
     ${CMAKE_CURRENT_SOURCE_DIR}/interaction_landscapes/*.py)
set(IL_PYTHON_COPIED "")
foreach(src ${IL_PYTHON_FILES})
  get_filename_component(name ${src} NAME)
  add_custom_command(OUTPUT ${IL_PYTHON_PACKAGE_DIR}/${name}
                     COMMAND ${CMAKE_COMMAND} -E copy_if_different ${src} ${IL_PYTHON_PACKAGE_DIR}/${name}
                     DEPENDS ${src}
                     COMMENT "Copying interaction_landscapes/${name}")
  list(APPEND IL_PYTHON_COPIED ${IL_PYTHON_PACKAGE_DIR}/${name})
endforeach()
add_custom_target(il_python_files ALL DEPENDS ${IL_PYTHON_COPIED})
add_dependencies(il_python il_python_files)

# Installed as <prefix>/lib/python3/dist-packages/interaction_landscapes by default: the
# folder Debian's /usr/bin/python3 searches under the prefix /usr (under another prefix, put
# it on PYTHONPATH). Not <libdir>: that is lib/x86_64-linux-gnu under /usr, which Python
# does not search. IL_PYTHON_INSTALL_DIR sets another folder, e.g. a venv's site-packages.
set(IL_PYTHON_INSTALL_DIR "lib/python3/dist-packages" CACHE STRING
    "Folder (absolute, or relative to the install prefix) that receives the interaction_landscapes package (a STRING: a PATH given on the command line would be made absolute against the current folder)")
install(TARGETS il_python LIBRARY DESTINATION ${IL_PYTHON_INSTALL_DIR}/interaction_landscapes
        COMPONENT python)
install(FILES ${IL_PYTHON_FILES} DESTINATION ${IL_PYTHON_INSTALL_DIR}/interaction_landscapes
        COMPONENT python)
# _installed.py tells the installed package where the installed scene library is, relative to
# the package folder; written at install time because `cmake --install --prefix` may choose
# another prefix than the configured one. __init__.py sets IL_SCENE_LIBRARY from it.
set(IL_PYTHON_SCENE_LIBRARY ${CMAKE_INSTALL_DATADIR}/interaction_landscapes/scenes/library)
install(CODE "
  set(il_package \"${IL_PYTHON_INSTALL_DIR}/interaction_landscapes\")
  if(NOT IS_ABSOLUTE \"\${il_package}\")
    set(il_package \"\${CMAKE_INSTALL_PREFIX}/\${il_package}\")
  endif()
  set(il_library \"${IL_PYTHON_SCENE_LIBRARY}\")
  if(NOT IS_ABSOLUTE \"\${il_library}\")
    set(il_library \"\${CMAKE_INSTALL_PREFIX}/\${il_library}\")
  endif()
  file(RELATIVE_PATH il_relative \"\${il_package}\" \"\${il_library}\")
  set(il_file \"\$ENV{DESTDIR}\${il_package}/_installed.py\")
  message(STATUS \"Installing: \${il_file}\")
  file(WRITE \"\${il_file}\"
       \"# Written by the install: the scene library relative to this folder.\\nSCENE_LIBRARY = '\${il_relative}'\\n\")
  list(APPEND CMAKE_INSTALL_MANIFEST_FILES \"\${il_file}\")
" COMPONENT python)

# The C++ twin of the benchmark's Python driver lives in the module (_ReferenceDriver);
# python/bench_driver.py measures both in one run.

if(IL_BUILD_TESTS)
  # pytest over python/tests: compares the module with the `landscape` CLI run on the same
  # inputs. -p no:cacheprovider and PYTHONDONTWRITEBYTECODE keep the source tree clean;
  # every test writes under pytest's tmp folder.
  add_test(NAME python
           COMMAND ${Python_EXECUTABLE} -m pytest -q -p no:cacheprovider
                   ${CMAKE_CURRENT_SOURCE_DIR}/tests)
  set_tests_properties(python PROPERTIES
    TIMEOUT 300
    ENVIRONMENT "PYTHONPATH=${PROJECT_BINARY_DIR}/python;PYTHONDONTWRITEBYTECODE=1;IL_LANDSCAPE_BIN=$<TARGET_FILE:landscape>;IL_SOURCE_DIR=${PROJECT_SOURCE_DIR};IL_BUILD_DIR=${PROJECT_BINARY_DIR};IL_CMAKE=${CMAKE_COMMAND}")
endif()
