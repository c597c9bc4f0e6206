# A program that uses the installed package:
#   cmake -S examples -B build-example -DCMAKE_PREFIX_PATH=<prefix> && cmake --build build-example
cmake_minimum_required(VERSION 3.22)
project(meshoffset_example LANGUAGES CXX)
find_package(meshoffset 0.1 REQUIRED)
add_executable(offset_in_memory offset_in_memory.cpp)
target_link_libraries(offset_in_memory PRIVATE meshoffset::meshoffset)
