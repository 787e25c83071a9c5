file(GLOB IL_CORE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
il_add_module(core SOURCES ${IL_CORE_SOURCES}
  PUBLIC_DEPS Eigen3::Eigen TBB::tbb nlohmann_json::nlohmann_json
  PRIVATE_DEPS tinyobjloader::tinyobjloader OpenMeshCore ZLIB::ZLIB)
