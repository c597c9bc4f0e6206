add_executable(meshoffset meshoffset.cpp batch.cpp cli_options.cpp image_io.cpp render_command.cpp)
target_link_libraries(meshoffset PRIVATE meshoffset_core meshoffset_render TBB::tbb PNG::PNG nlohmann_json::nlohmann_json)
meshoffset_warnings(meshoffset)
