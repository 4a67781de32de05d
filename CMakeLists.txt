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
option(MMREL_BUILD_PYTHON "Build the Python module (import mmrel) when pybind11 and Python are found" ON)
option(MMREL_BUILD_MPI "Build MPI support (mmrel::mpi, mpirun -np N mmrel run) when CMake finds MPI" ON)
option(MMREL_BUILD_FUZZ "Build the libFuzzer harnesses (tests/fuzz; clang, the fuzz preset)" OFF)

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
find_package(Cubature REQUIRED)  # joint probabilities of the first-order model; see cmake/FindCubature.cmake

# The Python module (python/): built when Debian's pybind11-dev and python3-dev are installed, for
# Debian's /usr/bin/python3 (which has the Debian numpy and pytest) unless -DPython3_EXECUTABLE says
# otherwise; an interpreter earlier on the PATH (pyenv, conda) may lack them.
if(MMREL_BUILD_PYTHON)
  if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
    set(Python3_EXECUTABLE /usr/bin/python3)
  endif()
  find_package(Python3 COMPONENTS Interpreter Development.Module)
  if(Python3_FOUND)
    find_package(pybind11 2.10 CONFIG)
  endif()
  if(Python3_FOUND AND pybind11_FOUND)
    set(MMREL_WITH_PYTHON ON)
    set(CMAKE_POSITION_INDEPENDENT_CODE ON)  # the static libraries are linked into the module
    # ... where hidden symbols keep their calls direct (no PLT / GOT indirection inside the module).
    set(CMAKE_CXX_VISIBILITY_PRESET hidden)
    set(CMAKE_VISIBILITY_INLINES_HIDDEN ON)
  else()
    message(STATUS "mmrel: the Python module is not built (install pybind11-dev and python3-dev)")
  endif()
endif()

# MPI ranks for `mmrel run` (mmrel/mc/mpi.hpp): built when Debian's libopenmpi-dev is installed.
if(MMREL_BUILD_MPI)
  find_package(MPI COMPONENTS CXX)
  if(MPI_CXX_FOUND)
    set(MMREL_WITH_MPI ON)
  else()
    message(STATUS "mmrel: MPI support is not built (install libopenmpi-dev and openmpi-bin)")
  endif()
endif()

# Each concern's public headers sit beside its sources (core/kinematics/arm.hpp) and are included as
# "mmrel/core/kinematics/arm.hpp", as installed: the build tree's include/mmrel/{core,mc} are links to
# the source folders. Private headers live in detail/ folders and are not installed.
set(MMREL_BUILD_INCLUDE_DIR ${PROJECT_BINARY_DIR}/include)
file(MAKE_DIRECTORY ${MMREL_BUILD_INCLUDE_DIR}/mmrel)
foreach(part core mc)
  file(CREATE_LINK ${PROJECT_SOURCE_DIR}/${part} ${MMREL_BUILD_INCLUDE_DIR}/mmrel/${part} SYMBOLIC)
endforeach()

add_library(mmrel_warnings INTERFACE)
target_compile_options(mmrel_warnings INTERFACE -Wall -Wextra -Wpedantic)
if(MMREL_NATIVE)
  target_compile_options(mmrel_warnings INTERFACE -march=native)
endif()

if(MMREL_BUILD_TESTS OR MMREL_BUILD_FUZZ)
  enable_testing()  # before python/, which registers its tests too
endif()
add_subdirectory(core)
add_subdirectory(mc)
if(MMREL_WITH_PYTHON)
  add_subdirectory(python)
endif()

# Test-only code shared by the tests and the benchmarks: the scalar reference sampler and fixtures.
if(MMREL_BUILD_TESTS OR MMREL_BUILD_BENCH)
  add_library(mmrel_test_support STATIC tests/support/scalar_reference.cpp)
  target_include_directories(mmrel_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/tests/support)
  target_link_libraries(mmrel_test_support PUBLIC mmrel_core mmrel_validation PRIVATE mmrel_warnings)
endif()
if(MMREL_BUILD_TESTS)
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()
if(MMREL_BUILD_BENCH)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()
if(MMREL_BUILD_FUZZ)
  add_subdirectory(tests/fuzz)
endif()

# Installed, exported package: research code calls find_package(mmrel) and links mmrel::core / mmrel::mc.
install(TARGETS mmrel_core mmrel_mc EXPORT mmrelTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
        RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
# The public headers of each concern; not detail/, the command line or the validation code.
install(DIRECTORY core/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/mmrel/core
        FILES_MATCHING PATTERN "*.hpp" PATTERN "detail" EXCLUDE)
install(DIRECTORY mc/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/mmrel/mc
        FILES_MATCHING PATTERN "*.hpp" PATTERN "detail" EXCLUDE PATTERN "cli" EXCLUDE PATTERN "validation" EXCLUDE)
include(cmake/legacy_headers.cmake)
mmrel_install_legacy_headers(${PROJECT_BINARY_DIR}/legacy-include)
install(EXPORT mmrelTargets NAMESPACE mmrel:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/mmrel)
if(MMREL_WITH_MPI)  # mmrel::mpi, found by mmrelConfig.cmake when installed
  install(TARGETS mmrel_mpi EXPORT mmrelMpiTargets ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
  install(EXPORT mmrelMpiTargets NAMESPACE mmrel:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/mmrel)
endif()
configure_package_config_file(cmake/mmrelConfig.cmake.in ${CMAKE_CURRENT_BINARY_DIR}/mmrelConfig.cmake
                              INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/mmrel)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/mmrelConfigVersion.cmake
                                 COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/mmrelConfig.cmake ${CMAKE_CURRENT_BINARY_DIR}/mmrelConfigVersion.cmake
              ${CMAKE_CURRENT_SOURCE_DIR}/cmake/FindGLPK.cmake
              ${CMAKE_CURRENT_SOURCE_DIR}/cmake/FindCubature.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/mmrel)
