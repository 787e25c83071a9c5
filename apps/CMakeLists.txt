# The CLI as a library (il::apps: runCli, for programs that add their own driver types) and
# the `landscape` tool, which is runCli with the built-in types. Every cmd_*.cpp registers
# its subcommands (see command.h).
file(GLOB IL_APP_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
list(REMOVE_ITEM IL_APP_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/landscape_main.cpp)
il_add_module(apps SOURCES ${IL_APP_SOURCES}
  PUBLIC_DEPS il::scenes
  PRIVATE_DEPS CLI11::CLI11 TBB::tbb nlohmann_json::nlohmann_json)
target_compile_definitions(il_apps PRIVATE IL_VERSION="${PROJECT_VERSION}")

add_executable(landscape landscape_main.cpp)
target_compile_options(landscape PRIVATE ${IL_WARNINGS})
target_link_libraries(landscape PRIVATE il::apps)
# The binary sits at build/bin/landscape so that README commands stay short.
set_target_properties(landscape PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
