# A research program that uses an installed mmrel through find_package (built and run by the test suite).
cmake_minimum_required(VERSION 3.22)
project(mmrel_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
find_package(mmrel REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE mmrel::mc)
# The include paths before issue 29, forwarded to the new ones (they warn, as they should).
add_executable(legacy_paths legacy_paths.cpp)
target_link_libraries(legacy_paths PRIVATE mmrel::mc)
