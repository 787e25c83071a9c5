# A separate project that uses the installed library:
#   cmake -S examples/consumer -B build-consumer -DCMAKE_PREFIX_PATH=<install prefix>
cmake_minimum_required(VERSION 3.21)
project(VortexConsumer LANGUAGES CXX)

find_package(InteractionLandscapes 0.5 REQUIRED)

add_executable(vortex vortex_main.cpp vortex_driver.cpp)
target_compile_features(vortex PRIVATE cxx_std_20)
target_link_libraries(vortex PRIVATE il::scenes il::apps)
