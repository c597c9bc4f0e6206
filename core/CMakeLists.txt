add_library(meshoffset_core STATIC
    error.cpp
    types/topology.cpp
    validate_mesh.cpp
    load_mesh.cpp
    write_mesh.cpp
    shapes.cpp
)
target_include_directories(meshoffset_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(meshoffset_core
    PUBLIC glm::glm
    PRIVATE TBB::tbb nanoflann::nanoflann OpenMeshCore)
meshoffset_warnings(meshoffset_core)
