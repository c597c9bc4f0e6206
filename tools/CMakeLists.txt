add_executable(meshoffset meshoffset.cpp cli_options.cpp)
target_link_libraries(meshoffset PRIVATE meshoffset_core meshoffset_render TBB::tbb)
meshoffset_warnings(meshoffset)
