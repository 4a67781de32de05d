#pragma once
// The production kernel on consecutive blocks of arm R1, one core: the body of BM_ProductionKernel in
// bench_sampler (the dispatched kernel) and in bench_kernel_isa (the kernel built for one
// instruction set). Items are arm-samples.
#include <benchmark/benchmark.h>

#include <cstdint>

#include "mmrel/mc/engine/detail/kernel.hpp"
#include "paper_arm.hpp"

namespace mmrel::bench {

inline void kernelOnConsecutiveBlocks(benchmark::State& state) {
  const mc::VerificationSystem system = paperArmR1();
  const mc::BatchedKernel kernel(system, 42);
  mc::KernelWorkspace workspace(kernel);
  mc::Tally tally;
  const std::uint64_t block = 1 << 16;
  std::uint64_t first = 0;
  for (auto _ : state) {
    kernel.evaluate(first, block, workspace, tally);
    first += block;
    benchmark::DoNotOptimize(tally.component_failures.data());
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations() * block));
}

}  // namespace mmrel::bench
