find_package(GTest REQUIRED)
include(GoogleTest)
add_executable(meshoffset_tests
    support/test_util.cpp
    validate_mesh_test.cpp
    cli_test.cpp
    mesh_io_test.cpp
    read_formats_test.cpp
    cloud_test.cpp
    clear_sheets_test.cpp
    pipeline_test.cpp
    patch_holes_test.cpp
    ball_pivot_test.cpp
    batch_test.cpp
    inward_test.cpp
    check_test.cpp
    thin_features_test.cpp
    real_world_test.cpp
)
target_include_directories(meshoffset_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(meshoffset_tests PRIVATE meshoffset_core GTest::gtest_main TBB::tbb nlohmann_json::nlohmann_json)
target_compile_definitions(meshoffset_tests PRIVATE
    MESHOFFSET_CLI="$<TARGET_FILE:meshoffset>"
    MESHOFFSET_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(meshoffset_tests meshoffset)
meshoffset_warnings(meshoffset_tests)
gtest_discover_tests(meshoffset_tests DISCOVERY_TIMEOUT 60)

add_executable(meshoffset_render_tests vk_context_test.cpp render_test.cpp surfel_prefilter_test.cpp surfel_rule_test.cpp support/test_util.cpp)
target_include_directories(meshoffset_render_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(meshoffset_render_tests PRIVATE MESHOFFSET_CLI="$<TARGET_FILE:meshoffset>"
    MESHOFFSET_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(meshoffset_render_tests meshoffset)
target_link_libraries(meshoffset_render_tests PRIVATE meshoffset_render GTest::gtest_main PNG::PNG)
meshoffset_warnings(meshoffset_render_tests)
if(MESHOFFSET_SANITIZE)
    # Lavapipe's JIT-compiled shaders keep allocations that LeakSanitizer cannot attribute to a
    # library (frames of an unknown module), so leaks are not looked for where Vulkan runs;
    # addresses and undefined behaviour still are.
    gtest_discover_tests(meshoffset_render_tests DISCOVERY_TIMEOUT 60 PROPERTIES ENVIRONMENT "ASAN_OPTIONS=detect_leaks=0")
else()
    gtest_discover_tests(meshoffset_render_tests DISCOVERY_TIMEOUT 60)
endif()

# core/ must never include Vulkan: only render/ -> core/ is allowed.
add_test(NAME core_does_not_include_vulkan
         COMMAND sh -c "! grep -rniE '#[[:space:]]*include[[:space:]]*[<\"](vulkan|render/)' '${PROJECT_SOURCE_DIR}/core'")

# The Python module, from the build tree, with the interpreter it was built for.
if(MESHOFFSET_PYTHON)
    add_test(NAME python_module COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider ${PROJECT_SOURCE_DIR}/python/tests)
    set(python_env "PYTHONPATH=${PROJECT_BINARY_DIR}/python;MESHOFFSET_CLI=$<TARGET_FILE:meshoffset>")
    if(MESHOFFSET_SANITIZE)
        # The interpreter is not instrumented: the sanitizer runtime must be loaded first.
        execute_process(COMMAND ${CMAKE_CXX_COMPILER} -print-file-name=libasan.so OUTPUT_VARIABLE asan OUTPUT_STRIP_TRAILING_WHITESPACE)
        execute_process(COMMAND ${CMAKE_CXX_COMPILER} -print-file-name=libubsan.so OUTPUT_VARIABLE ubsan OUTPUT_STRIP_TRAILING_WHITESPACE)
        list(APPEND python_env "LD_PRELOAD=${asan}:${ubsan}" "ASAN_OPTIONS=detect_leaks=0")
    endif()
    set_tests_properties(python_module PROPERTIES ENVIRONMENT "${python_env}")
endif()

# The installed package: headers, library and CMake config are enough to build and run examples/.
set(example_flags "")
if(MESHOFFSET_SANITIZE)
    set(example_flags "-fsanitize=address,undefined")
endif()
add_test(NAME installed_package_example
         COMMAND bash ${PROJECT_SOURCE_DIR}/tests/install_test.sh ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR} "${example_flags}")
