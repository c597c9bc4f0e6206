add_library(meshoffset_core STATIC
    error.cpp
    types/topology.cpp
    validate_mesh.cpp
    io/read_formats.cpp
    load_mesh.cpp
    write_mesh.cpp
    shapes.cpp
    parallel.cpp
    geom/point_triangle.cpp
    geom/intersect.cpp
    index/triangle_tree.cpp
    spacing.cpp
    local_spacing.cpp
    sample_surface.cpp
    offset_sheets.cpp
    trim_exact.cpp
    trim_points.cpp
    assign_normals.cpp
    poisson_decimate.cpp
    ball_pivot_interior.cpp
    patch_holes.cpp
    two_sided.cpp
    solid.cpp
    repair_input.cpp
    pipeline.cpp
    operations.cpp
    write_cloud.cpp
    evaluate.cpp
    geom/predicates.cpp
    geom/winding.cpp
    geom/fast_winding.cpp
    check/crossing_pairs.cpp
    check/check_offset.cpp
)
target_include_directories(meshoffset_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/include)
target_link_libraries(meshoffset_core
    PUBLIC glm::glm
    PRIVATE TBB::tbb OpenMeshCore nlohmann_json::nlohmann_json)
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
