add_executable(landscape landscape_main.cpp)
target_compile_options(landscape PRIVATE ${IL_WARNINGS})
target_link_libraries(landscape PRIVATE il::scenes CLI11::CLI11 TBB::tbb)
# The binary sits at build/bin/landscape so that README commands stay short.
set_target_properties(landscape PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
