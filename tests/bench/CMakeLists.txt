find_package(benchmark REQUIRED)
file(GLOB IL_BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_bench.cpp)
foreach(src ${IL_BENCH_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_compile_options(${name} PRIVATE ${IL_WARNINGS})
  target_link_libraries(${name} PRIVATE il::scenes benchmark::benchmark_main)
endforeach()

# One dam-break run per process, with the process's peak RSS (scripts/peer_dam_break.sh).
add_executable(sph_time_to_solution sph_time_to_solution.cpp)
target_compile_options(sph_time_to_solution PRIVATE ${IL_WARNINGS})
target_link_libraries(sph_time_to_solution PRIVATE il::sph CLI11::CLI11 nlohmann_json::nlohmann_json)
