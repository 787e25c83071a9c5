file(GLOB IL_SCENES_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
il_add_module(scenes SOURCES ${IL_SCENES_SOURCES}
  PUBLIC_DEPS il::drivers il::landscape il::analysis nlohmann_json::nlohmann_json)
target_compile_definitions(il_scenes PRIVATE IL_SCENE_LIBRARY_DIR="${PROJECT_SOURCE_DIR}/scenes/library")
