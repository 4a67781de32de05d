file(GLOB MMREL_BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bench_*.cpp)
foreach(source ${MMREL_BENCH_SOURCES})
  get_filename_component(name ${source} NAME_WE)
  add_executable(${name} ${source})
  target_link_libraries(${name} PRIVATE mmrel_mc mmrel_test_support benchmark::benchmark benchmark::benchmark_main mmrel_warnings)
  target_compile_definitions(${name} PRIVATE MMREL_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endforeach()
target_link_libraries(bench_limits PRIVATE nlohmann_json::nlohmann_json)
target_link_libraries(bench_cell PRIVATE nlohmann_json::nlohmann_json)
# The C++ side of the peer benchmark (bench/peers/run.py); not a Google Benchmark program.
add_executable(bench_peer_cpp peers/peer_cpp.cpp)
target_link_libraries(bench_peer_cpp PRIVATE mmrel_mc mmrel_validation mmrel_warnings)

# The kernel built for a single instruction set (as the cross-ISA test does), linked without mmrel_mc's
# dispatched copy: what a CPU without AVX-512 runs.
# The kernel's arithmetic with its floating-point flags here too (source properties are per folder).
set_source_files_properties(${MMREL_KERNEL_ARITHMETIC} DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}
                            PROPERTIES COMPILE_OPTIONS "${MMREL_KERNEL_FLAGS}")
foreach(arch x86-64-v3 x86-64)
  string(REPLACE "-" "_" suffix ${arch})
  add_executable(bench_kernel_isa_${suffix} isa/bench_kernel_isa.cpp ${MMREL_KERNEL_UNITS})
  target_compile_definitions(bench_kernel_isa_${suffix} PRIVATE MMREL_KERNEL_SINGLE_TARGET)
  target_compile_options(bench_kernel_isa_${suffix} PRIVATE -march=${arch})
  target_link_libraries(bench_kernel_isa_${suffix} PRIVATE mmrel_core mmrel_validation TBB::tbb benchmark::benchmark
                                                           mmrel_warnings)
endforeach()
