file(GLOB IL_ANALYSIS_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
# Applications on signatures; depends on the pipeline (landscape), never the reverse.
il_add_module(analysis SOURCES ${IL_ANALYSIS_SOURCES}
  PUBLIC_DEPS il::landscape
  PRIVATE_DEPS nlohmann_json::nlohmann_json)
