# `cmake --install build --prefix P`: libraries, headers, the CLI, the scene library and
# dataset specs, and the CMake package InteractionLandscapes (docs/embedding.md).
include(CMakePackageConfigHelpers)

set(IL_CMAKE_INSTALL_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/InteractionLandscapes)
set(IL_DATA_INSTALL_DIR ${CMAKE_INSTALL_DATADIR}/interaction_landscapes)

install(TARGETS il_flags il_core il_sph il_drivers il_landscape il_analysis il_scenes il_apps
                il_all
        EXPORT InteractionLandscapesTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(TARGETS landscape RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

# Headers as consumers spell them: <prefix>/include/il/<module>/<name>.h. The CLI module
# installs only its entry point; its subcommand plumbing (command.h) is internal.
foreach(module core sph drivers landscape analysis scenes)
  install(DIRECTORY ${PROJECT_SOURCE_DIR}/${module}/
          DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/il/${module}
          FILES_MATCHING PATTERN "*.h")
endforeach()
install(FILES ${PROJECT_SOURCE_DIR}/apps/cli.h DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/il/apps)

install(DIRECTORY ${PROJECT_SOURCE_DIR}/scenes/library ${PROJECT_SOURCE_DIR}/scenes/datasets
        DESTINATION ${IL_DATA_INSTALL_DIR}/scenes)

install(EXPORT InteractionLandscapesTargets NAMESPACE il:: DESTINATION ${IL_CMAKE_INSTALL_DIR})

# The x86 extensions the flags enable, as /proc/cpuinfo names them: the package refuses a
# machine without them (the library would die there of an illegal instruction).
set(IL_REQUIRED_CPU_FLAGS "")
execute_process(COMMAND ${CMAKE_CXX_COMPILER} ${IL_ARCH_FLAGS} -dM -E -x c++ /dev/null
                OUTPUT_VARIABLE IL_PREDEFINED ERROR_QUIET RESULT_VARIABLE IL_PREDEFINED_RC)
if(IL_PREDEFINED_RC EQUAL 0)
  foreach(pair __SSSE3__=ssse3 __SSE4_1__=sse4_1 __SSE4_2__=sse4_2 __POPCNT__=popcnt __AVX__=avx
               __AVX2__=avx2 __FMA__=fma __BMI2__=bmi2 __F16C__=f16c __AVX512F__=avx512f)
    string(REPLACE "=" ";" pair "${pair}")
    list(GET pair 0 macro)
    list(GET pair 1 flag)
    if(IL_PREDEFINED MATCHES "#define ${macro} ")
      list(APPEND IL_REQUIRED_CPU_FLAGS ${flag})
    endif()
  endforeach()
endif()

configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/InteractionLandscapesConfig.cmake.in
                              ${PROJECT_BINARY_DIR}/InteractionLandscapesConfig.cmake
                              INSTALL_DESTINATION ${IL_CMAKE_INSTALL_DIR}
                              PATH_VARS IL_DATA_INSTALL_DIR)
# 0.x: a minor version may change the API, so 0.2 accepts 0.2.* only.
write_basic_package_version_file(${PROJECT_BINARY_DIR}/InteractionLandscapesConfigVersion.cmake
                                 COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/InteractionLandscapesConfig.cmake
              ${PROJECT_BINARY_DIR}/InteractionLandscapesConfigVersion.cmake
        DESTINATION ${IL_CMAKE_INSTALL_DIR})
