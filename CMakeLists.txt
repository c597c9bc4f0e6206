cmake_minimum_required(VERSION 3.22)
project(meshoffset VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
    set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(MESHOFFSET_TESTS "Build the GoogleTest suite" ON)
option(MESHOFFSET_PYTHON "Build the Python module (pybind11, numpy)" ON)
option(MESHOFFSET_BENCH "Build the benchmarks (extra dependencies)" OFF)
option(MESHOFFSET_FUZZ "Build only core/ and the libFuzzer targets, with ASan and UBSan (clang)" OFF)
option(MESHOFFSET_SANITIZE "Build everything with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
if(MESHOFFSET_FUZZ OR MESHOFFSET_SANITIZE)
    add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer -g)
    add_link_options(-fsanitize=address,undefined)
endif()
if(MESHOFFSET_FUZZ)
    add_compile_options(-fsanitize=fuzzer-no-link)
endif()

include(GNUInstallDirs)
find_package(glm REQUIRED)
find_package(TBB REQUIRED)
find_package(Vulkan REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(PNG REQUIRED)

# Warnings are per target, never in the global flags.
function(meshoffset_warnings target)
    target_compile_options(${target} PRIVATE -Wall -Wextra -Wshadow -Wno-missing-field-initializers)
endfunction()

add_subdirectory(core)
if(MESHOFFSET_FUZZ)
    add_subdirectory(fuzz)
    return()
endif()
add_subdirectory(shaders)
add_subdirectory(render)
add_subdirectory(tools)
if(MESHOFFSET_PYTHON)
    add_subdirectory(python)
endif()

# cmake --install: the library, its two public headers, the CLI, and a package config for
# find_package(meshoffset) -> meshoffset::meshoffset.
include(CMakePackageConfigHelpers)
install(TARGETS meshoffset_lib EXPORT meshoffsetTargets
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR} ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(TARGETS meshoffset RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY include/meshoffset DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(EXPORT meshoffsetTargets NAMESPACE meshoffset:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/meshoffset)
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/meshoffsetConfig.cmake
     "include(\"\${CMAKE_CURRENT_LIST_DIR}/meshoffsetTargets.cmake\")\n")
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/meshoffsetConfigVersion.cmake
                                 COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/meshoffsetConfig.cmake ${CMAKE_CURRENT_BINARY_DIR}/meshoffsetConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/meshoffset)
if(MESHOFFSET_TESTS)
    enable_testing()
    add_subdirectory(tests)
endif()
if(MESHOFFSET_BENCH)
    add_subdirectory(bench)
endif()
