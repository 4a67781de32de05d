// The production kernel built for one instruction set (bench/CMakeLists.txt builds this file once per
// target: x86-64-v3 = AVX2 + FMA, and the x86-64 baseline), on arm R1, one core. bench_sampler's
// BM_ProductionKernel measures the kernel the library dispatches to (AVX-512 where the CPU has it);
// these say what a machine without AVX-512 gets. Items are arm-samples.
#include "../kernel_benchmark.hpp"

namespace {

void BM_ProductionKernelOneTarget(benchmark::State& state) {
  mmrel::bench::kernelOnConsecutiveBlocks(state);
}
BENCHMARK(BM_ProductionKernelOneTarget)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
