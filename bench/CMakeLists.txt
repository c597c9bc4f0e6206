# Built only with -DMESHOFFSET_BENCH=ON (scripts/install-bench-deps.sh installs what it needs).
list(APPEND CMAKE_MODULE_PATH /usr/lib/x86_64-linux-gnu/cmake/OpenVDB /usr/local/lib/cmake/OpenVDB)
find_package(OpenVDB REQUIRED COMPONENTS openvdb)
add_executable(vdb_offset vdb_offset.cpp)
target_link_libraries(vdb_offset PRIVATE meshoffset_core OpenVDB::openvdb nlohmann_json::nlohmann_json)
meshoffset_warnings(vdb_offset)
# nanoflann only for the comparison: the pipeline's flat grid measured faster (bench/results/triangle-index.md).
find_package(nanoflann REQUIRED)
add_executable(triangle_index triangle_index.cpp triangle_grid.cpp)
target_link_libraries(triangle_index PRIVATE meshoffset_core nanoflann::nanoflann nlohmann_json::nlohmann_json)
meshoffset_warnings(triangle_index)
add_executable(visibility_bound visibility_bound.cpp)
target_link_libraries(visibility_bound PRIVATE meshoffset_core nlohmann_json::nlohmann_json)
meshoffset_warnings(visibility_bound)
