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
meshoffset_warnings(meshoffset_core)
