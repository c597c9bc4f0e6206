# The Python module `meshoffset` (pybind11, numpy), built into build/python/ so that
# `PYTHONPATH=build/python python3 -c "import meshoffset"` works from the build tree.
find_package(Python3 REQUIRED COMPONENTS Interpreter Development)
find_package(pybind11 CONFIG REQUIRED)
pybind11_add_module(meshoffset_python module.cpp)
set_target_properties(meshoffset_python PROPERTIES OUTPUT_NAME meshoffset
                      LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/python)
target_link_libraries(meshoffset_python PRIVATE meshoffset_lib)
meshoffset_warnings(meshoffset_python)
# Installed beside the library: lib/python3/dist-packages -> lib.
set_target_properties(meshoffset_python PROPERTIES INSTALL_RPATH "$ORIGIN/../..")
install(TARGETS meshoffset_python LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}/python3/dist-packages)
