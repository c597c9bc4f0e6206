# Grouped as the pipeline runs: read the input (io, input), make the offset cloud (cloud),
# mesh it (mesh), check it (check); geom, index and types serve them all.
add_library(meshoffset_core STATIC
    error.cpp
    parallel.cpp
    shapes.cpp
    types/topology.cpp
    geom/point_triangle.cpp
    geom/intersect.cpp
    geom/triangle_distance.cpp
    geom/predicates.cpp
    geom/winding.cpp
    geom/fast_winding.cpp
    index/triangle_tree.cpp
    io/read_formats.cpp
    io/load_mesh.cpp
    io/write_mesh.cpp
    io/write_cloud.cpp
    input/validate_mesh.cpp
    input/solid.cpp
    input/repair_input.cpp
    input/two_sided.cpp
    cloud/spacing.cpp
    cloud/local_spacing.cpp
    cloud/sample_surface.cpp
    cloud/offset_sheets.cpp
    cloud/clear_sheets.cpp
    cloud/trim_exact.cpp
    cloud/trim_points.cpp
    cloud/assign_normals.cpp
    cloud/poisson_decimate.cpp
    mesh/ball_pivot_interior.cpp
    mesh/patch_holes.cpp
    check/crossing_pairs.cpp
    check/check_offset.cpp
    check/evaluate.cpp
    pipeline.cpp
    operations.cpp
)
target_include_directories(meshoffset_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/include)
target_link_libraries(meshoffset_core
    PUBLIC glm::glm
    PRIVATE TBB::tbb nlohmann_json::nlohmann_json)
# Linked into the shared library below.
set_target_properties(meshoffset_core PROPERTIES POSITION_INDEPENDENT_CODE ON)
meshoffset_warnings(meshoffset_core)

# The installable library: the public API (include/meshoffset/) over a private copy of the
# core; only standard-library types cross its boundary, so users need no other package.
add_library(meshoffset_lib SHARED api.cpp)
add_library(meshoffset::meshoffset ALIAS meshoffset_lib)
set_target_properties(meshoffset_lib PROPERTIES OUTPUT_NAME meshoffset EXPORT_NAME meshoffset
                      VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR})
target_include_directories(meshoffset_lib PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
                                                 $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_compile_definitions(meshoffset_lib PRIVATE MESHOFFSET_VERSION="${PROJECT_VERSION}")
target_link_libraries(meshoffset_lib PRIVATE meshoffset_core TBB::tbb nlohmann_json::nlohmann_json)
target_compile_features(meshoffset_lib PUBLIC cxx_std_20)
meshoffset_warnings(meshoffset_lib)
