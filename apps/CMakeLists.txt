# Every cmd_*.cpp registers its subcommands (see command.h).
file(GLOB IL_APP_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(landscape ${IL_APP_SOURCES})
target_compile_options(landscape PRIVATE ${IL_WARNINGS})
target_include_directories(landscape PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(landscape PRIVATE il::scenes CLI11::CLI11 TBB::tbb nlohmann_json::nlohmann_json)
# The binary sits at build/bin/landscape so that README commands stay short.
set_target_properties(landscape PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
