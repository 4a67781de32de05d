include(GoogleTest)
# One executable per test file, in the folder of the concern it tests (tests/core/kinematics/test_ik.cpp
# tests core/kinematics/ik); each test is registered with CTest individually.
file(GLOB_RECURSE MMREL_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/core/test_*.cpp
     ${CMAKE_CURRENT_SOURCE_DIR}/mc/test_*.cpp)
foreach(source ${MMREL_TEST_SOURCES})
  get_filename_component(name ${source} NAME_WE)
  add_executable(${name} ${source})
  target_link_libraries(${name} PRIVATE mmrel_mc mmrel_test_support nlohmann_json::nlohmann_json GTest::gtest_main mmrel_warnings)
  target_compile_definitions(${name} PRIVATE MMREL_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                                             MMREL_CLI="$<TARGET_FILE:mmrel>")
  if(MMREL_WITH_MPI)
    target_compile_definitions(${name} PRIVATE MMREL_MPIEXEC="${MPIEXEC_EXECUTABLE}")
  endif()
  add_dependencies(${name} mmrel)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
endforeach()

# Research code links an installed mmrel with find_package(mmrel): install into the build tree, build
# examples/consumer against that prefix, and run it. The consumer gets the libraries' instrumentation
# (the sanitizer presets' flags, the coverage preset's per-build-type --coverage).
string(TOUPPER "${CMAKE_BUILD_TYPE}" build_type_upper)
add_test(NAME Package.ConsumerFindPackage
         COMMAND ${CMAKE_COMMAND} -DBUILD_DIR=${PROJECT_BINARY_DIR} -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
                 -DGENERATOR=${CMAKE_GENERATOR} "-DCXX_FLAGS=${CMAKE_CXX_FLAGS}"
                 "-DLINKER_FLAGS=${CMAKE_EXE_LINKER_FLAGS} ${CMAKE_EXE_LINKER_FLAGS_${build_type_upper}}"
                 "-DPYTHON=$<$<BOOL:${MMREL_WITH_PYTHON}>:${Python3_EXECUTABLE}>" "-DPYTHON_DIR=${MMREL_PYTHON_INSTALL_DIR}"
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/consumer_test.cmake)
set_tests_properties(Package.ConsumerFindPackage PROPERTIES TIMEOUT 600)

# The kernel gives the same bits on every instruction set: the run-time dispatched library against
# single-target builds of the kernel for AVX2 (x86-64-v3) and for the x86-64 baseline (no FMA
# instructions: std::fma in software), compared by a fingerprint of a fixed run.
set(fingerprint_source ${CMAKE_CURRENT_SOURCE_DIR}/mc/engine/kernel_fingerprint.cpp)
add_executable(kernel_fingerprint ${fingerprint_source})
target_link_libraries(kernel_fingerprint PRIVATE mmrel_mc mmrel_validation)
set(MMREL_FINGERPRINTS $<TARGET_FILE:kernel_fingerprint>)
set(MMREL_FINGERPRINT_ARCHS x86-64)
if(EXISTS /proc/cpuinfo)
  file(READ /proc/cpuinfo MMREL_CPUINFO)
  if(MMREL_CPUINFO MATCHES " avx2 " AND MMREL_CPUINFO MATCHES " fma ")
    list(APPEND MMREL_FINGERPRINT_ARCHS x86-64-v3)  # only where the build machine can run it
  endif()
endif()
# The kernel's arithmetic with its floating-point flags here too (source properties are per folder).
set_source_files_properties(${MMREL_KERNEL_ARITHMETIC} DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}
                            PROPERTIES COMPILE_OPTIONS "${MMREL_KERNEL_FLAGS}")
foreach(arch ${MMREL_FINGERPRINT_ARCHS})
  string(REPLACE "-" "_" suffix ${arch})
  add_executable(kernel_fingerprint_${suffix} ${fingerprint_source} ${MMREL_KERNEL_UNITS})
  target_compile_definitions(kernel_fingerprint_${suffix} PRIVATE MMREL_KERNEL_SINGLE_TARGET)
  target_compile_options(kernel_fingerprint_${suffix} PRIVATE -march=${arch})
  target_link_libraries(kernel_fingerprint_${suffix} PRIVATE mmrel_core mmrel_validation TBB::tbb)
  list(APPEND MMREL_FINGERPRINTS $<TARGET_FILE:kernel_fingerprint_${suffix}>)
endforeach()
string(REPLACE ";" "|" MMREL_FINGERPRINT_LIST "${MMREL_FINGERPRINTS}")
add_test(NAME Kernel.SameBitsOnEveryInstructionSet
         COMMAND ${CMAKE_COMMAND} "-DPROGRAMS=${MMREL_FINGERPRINT_LIST}" -P ${CMAKE_CURRENT_SOURCE_DIR}/compare_outputs.cmake)
