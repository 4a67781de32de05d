cmake_minimum_required(VERSION 3.22)
project(mmrel VERSION 0.1.0 LANGUAGES CXX
        DESCRIPTION "Monte Carlo verification of kinematic reliability bounds of multi-manipulator systems")

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(MMREL_BUILD_TESTS "Build the GoogleTest suite" ON)
option(MMREL_BUILD_BENCH "Build the Google Benchmark programs" ON)
option(MMREL_NATIVE "Compile for the build machine's instruction set (-march=native)" OFF)

include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

# Every dependency is a Debian 12 package; nothing is downloaded at build time.
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(TBB REQUIRED)
find_package(Boost 1.74 REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(CLI11 REQUIRED)
list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
find_package(GLPK REQUIRED)  # LP bounds; Debian libglpk-dev ships no CMake package, see cmake/FindGLPK.cmake

add_library(mmrel_warnings INTERFACE)
target_compile_options(mmrel_warnings INTERFACE -Wall -Wextra -Wpedantic)
if(MMREL_NATIVE)
  target_compile_options(mmrel_warnings INTERFACE -march=native)
endif()

add_subdirectory(core)
add_subdirectory(mc)

# Validation-only code shared by the tests and the benchmarks (not part of the installed library).
if(MMREL_BUILD_TESTS OR MMREL_BUILD_BENCH)
  add_library(mmrel_validation STATIC tests/support/scalar_reference.cpp)
  target_include_directories(mmrel_validation PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/tests/support)
  target_link_libraries(mmrel_validation PUBLIC mmrel_core PRIVATE mmrel_warnings)
endif()
if(MMREL_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()
if(MMREL_BUILD_BENCH)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()

# Installed, exported package: research code calls find_package(mmrel) and links mmrel::core / mmrel::mc.
install(TARGETS mmrel_core mmrel_mc EXPORT mmrelTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
        RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY core/include/ mc/include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(EXPORT mmrelTargets NAMESPACE mmrel:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/mmrel)
configure_package_config_file(cmake/mmrelConfig.cmake.in ${CMAKE_CURRENT_BINARY_DIR}/mmrelConfig.cmake
                              INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/mmrel)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/mmrelConfigVersion.cmake
                                 COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/mmrelConfig.cmake ${CMAKE_CURRENT_BINARY_DIR}/mmrelConfigVersion.cmake
              ${CMAKE_CURRENT_SOURCE_DIR}/cmake/FindGLPK.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/mmrel)
