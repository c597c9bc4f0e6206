add_library(meshoffset_render STATIC
    vk_context.cpp
    mesh_image.cpp
    surfel_prefilter.cpp
    surfel_vulkan.cpp
)
add_dependencies(meshoffset_render meshoffset_shaders)
target_include_directories(meshoffset_render PUBLIC ${CMAKE_CURRENT_SOURCE_DIR} PRIVATE ${MESHOFFSET_SPIRV_DIR})
target_link_libraries(meshoffset_render PUBLIC meshoffset_core PRIVATE Vulkan::Vulkan)
meshoffset_warnings(meshoffset_render)
