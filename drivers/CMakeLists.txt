file(GLOB IL_DRIVERS_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
# Assimp (animation loading) is private: its headers stay in animation_loader*.cpp.
il_add_module(drivers SOURCES ${IL_DRIVERS_SOURCES}
  PUBLIC_DEPS il::core il::sph
  PRIVATE_DEPS ZLIB::ZLIB assimp::assimp)
