file(GLOB IL_LANDSCAPE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
il_add_module(landscape SOURCES ${IL_LANDSCAPE_SOURCES}
  PUBLIC_DEPS il::core
  PRIVATE_DEPS OpenVDB::openvdb nlohmann_json::nlohmann_json)
