# Shaders are compiled to SPIR-V in the build tree and embedded as uint32_t arrays
# (glslangValidator --vn), so nothing is loaded from the working directory at run time.
find_program(GLSLANG_VALIDATOR glslangValidator REQUIRED)
set(MESHOFFSET_SHADERS mesh.vert mesh.frag surfel_gather.comp)
set(generated)
foreach(shader ${MESHOFFSET_SHADERS})
    string(REPLACE "." "_" var ${shader})
    set(out ${CMAKE_CURRENT_BINARY_DIR}/spirv/${var}.h)
    add_custom_command(
        OUTPUT ${out}
        COMMAND ${CMAKE_COMMAND} -E make_directory ${CMAKE_CURRENT_BINARY_DIR}/spirv
        COMMAND ${GLSLANG_VALIDATOR} -V --quiet --vn ${var}_spv -o ${out} ${CMAKE_CURRENT_SOURCE_DIR}/${shader}
        DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${shader}
        COMMENT "SPIR-V ${shader}")
    list(APPEND generated ${out})
endforeach()
add_custom_target(meshoffset_shaders DEPENDS ${generated})
set(MESHOFFSET_SPIRV_DIR ${CMAKE_CURRENT_BINARY_DIR} PARENT_SCOPE)
