#pragma once
// The one deterministic block loop of the sampling estimators (the crude kernel, importance sampling,
// subset simulation's levels). The items [0, items) (samples, or chains) are cut into blocks of a
// fixed size; block b holds [b * block_size, min((b + 1) * block_size, items)). Waves of a fixed
// number of blocks run in parallel; the blocks' results are reduced in block order, and a stopping
// rule is checked at each block boundary. Since every random number is a pure function of (seed,
// sample, dimension), the outcome depends on the plan alone: not on the thread count, the
// scheduling, or (later) which process ran which block.
#include <algorithm>
#include <cstdint>
#include <functional>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "mmrel/core/error.hpp"

#include <tbb/enumerable_thread_specific.h>
#include <tbb/info.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

namespace mmrel::mc {

struct BlockPlan {
  std::uint64_t items = 0;
  std::uint64_t block_size = 1;        ///< part of the reproducibility contract
  std::uint64_t blocks_per_wave = 64;  ///< part of the deterministic reduction order
  int threads = 0;                     ///< 0: all cores

  std::uint64_t blockCount() const {
    return block_size == 0 ? 0 : items / block_size + (items % block_size != 0 ? 1 : 0);
  }
  /// The threads asked for (0: the machine's), at least 1.
  int threadsAsked() const {
    return threads > 0 ? threads : std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
  }
  /// The number of workers that run: the threads asked for, capped by the machine's concurrency
  /// (TBB runs no more) and by the blocks of the largest wave (a wave of w blocks keeps at most w
  /// workers busy). A function of the plan and the machine, never of scheduling.
  int workers() const {
    const std::uint64_t widest = std::min(blocks_per_wave, std::max<std::uint64_t>(1, blockCount()));
    const auto machine = static_cast<std::uint64_t>(std::max(1, tbb::info::default_concurrency()));
    return static_cast<int>(std::min({static_cast<std::uint64_t>(threadsAsked()), machine, widest}));
  }
};

struct BlockRun {
  std::uint64_t blocks = 0;  ///< blocks reduced
  std::uint64_t items = 0;   ///< items in those blocks
  bool stopped = false;      ///< the stopping rule ended the run (possibly at the last block)
};

/// Runs the plan. `make_workspace()` makes one Workspace per worker (allocated once, reused);
/// `evaluate(first, count, workspace, result)` overwrites `result` with the block's; `reduce(result)`
/// is called in block order and returns true to stop at that block boundary; `after_wave(items)` is
/// called from the calling thread after each wave with the items reduced so far; then `interrupted()`,
/// and if it returns true the run ends by throwing Interrupted (the wave's workers have finished).
template <class Result, class Workspace>
BlockRun runBlocks(const BlockPlan& plan, const std::function<Workspace()>& make_workspace,
                   const std::function<void(std::uint64_t, std::uint64_t, Workspace&, Result&)>& evaluate,
                   const std::function<bool(const Result&)>& reduce,
                   const std::function<void(std::uint64_t)>& after_wave = {},
                   const InterruptCheck& interrupted = {}) {
  if (plan.block_size == 0 || plan.blocks_per_wave == 0)
    throw std::invalid_argument("runBlocks: block_size and blocks_per_wave must be >= 1");
  tbb::task_arena arena(plan.workers());
  tbb::enumerable_thread_specific<Workspace> workspaces(make_workspace);
  const std::uint64_t total = plan.blockCount();
  std::vector<Result> wave(
      static_cast<std::size_t>(std::min(plan.blocks_per_wave, std::max<std::uint64_t>(total, 1))));
  BlockRun run;
  for (std::uint64_t next = 0; next < total && !run.stopped;) {
    const std::uint64_t count = std::min<std::uint64_t>(wave.size(), total - next);
    arena.execute([&] {
      tbb::parallel_for(std::uint64_t{0}, count, [&](std::uint64_t w) {
        const std::uint64_t first = (next + w) * plan.block_size;
        evaluate(first, std::min(plan.block_size, plan.items - first), workspaces.local(),
                 wave[static_cast<std::size_t>(w)]);
      });
    });
    for (std::uint64_t w = 0; w < count && !run.stopped; ++w) {
      const std::uint64_t first = (next + w) * plan.block_size;
      run.items += std::min(plan.block_size, plan.items - first);
      ++run.blocks;
      run.stopped = reduce(wave[static_cast<std::size_t>(w)]);
    }
    next += count;
    if (after_wave) after_wave(run.items);
    if (interrupted && interrupted())
      throw Interrupted("interrupted after " + std::to_string(run.items) + " of " +
                        std::to_string(plan.items));
  }
  return run;
}

}  // namespace mmrel::mc
