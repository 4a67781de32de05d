#pragma once
// The one deterministic block loop of the sampling estimators (the crude kernel, importance sampling,
// subset simulation's levels). The items [0, items) (samples, or chains) are cut into blocks of a
// fixed size; block b holds [b * block_size, min((b + 1) * block_size, items)). Waves of a fixed
// number of blocks run in parallel; the blocks' results are reduced in block order, and a stopping
// rule is checked at each block boundary. Since every random number is a pure function of (seed,
// sample, dimension), the outcome depends on the plan alone: not on the thread count, the
// scheduling, or (later) which process ran which block.
#include <algorithm>
#include <atomic>
#include <cstdint>
#include <exception>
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
  /// A resumed run's first block: the blocks before it were reduced by an earlier run (their
  /// result is the caller's); the blocks from it on are the ones an uninterrupted run would reduce.
  std::uint64_t first_block = 0;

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
  std::uint64_t blocks = 0;  ///< blocks reduced, from block 0 (a resumed run's earlier ones included)
  std::uint64_t items = 0;   ///< items in those blocks
  bool stopped = false;      ///< the stopping rule ended the run (possibly at the last block)
};

#ifdef MMREL_BLOCK_RUNNER_STD_THREADS
/// The tsan preset's workers: std::threads over an atomic block index, one workspace each. Debian's
/// libtbb is not instrumented, so ThreadSanitizer cannot see TBB's hand-overs and reports each as a
/// race; with these it sees every synchronization of the runner and checks the estimators' own code.
/// The same blocks, the same reduction order, the same numbers.
template <class Result, class Workspace>
class WaveWorkers {
 public:
  WaveWorkers(int workers, const std::function<Workspace()>& make_workspace) {
    for (int t = 0; t < workers; ++t) workspaces_.push_back(make_workspace());
  }
  // evaluate_block(w, workspace) for w in [0, count).
  template <class EvaluateBlock>
  void run(std::uint64_t count, const EvaluateBlock& evaluate_block) {
    std::atomic<std::uint64_t> claimed{0};
    std::vector<std::exception_ptr> errors(workspaces_.size());
    std::vector<std::thread> threads;
    for (std::size_t t = 0; t < workspaces_.size(); ++t) {
      threads.emplace_back([&, t] {
        try {
          for (std::uint64_t w; (w = claimed.fetch_add(1)) < count;) evaluate_block(w, workspaces_[t]);
        } catch (...) {
          errors[t] = std::current_exception();
        }
      });
    }
    for (std::thread& thread : threads) thread.join();
    for (const std::exception_ptr& error : errors)
      if (error) std::rethrow_exception(error);
  }

 private:
  std::vector<Workspace> workspaces_;
};
#else
/// The workers: a TBB arena of the plan's worker count, one workspace per TBB thread.
template <class Result, class Workspace>
class WaveWorkers {
 public:
  WaveWorkers(int workers, const std::function<Workspace()>& make_workspace)
      : arena_(workers), workspaces_(make_workspace) {}
  // evaluate_block(w, workspace) for w in [0, count).
  template <class EvaluateBlock>
  void run(std::uint64_t count, const EvaluateBlock& evaluate_block) {
    arena_.execute([&] {
      tbb::parallel_for(std::uint64_t{0}, count,
                        [&](std::uint64_t w) { evaluate_block(w, workspaces_.local()); });
    });
  }

 private:
  tbb::task_arena arena_;
  tbb::enumerable_thread_specific<Workspace> workspaces_;
};
#endif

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
  WaveWorkers<Result, Workspace> workers(plan.workers(), make_workspace);
  const std::uint64_t total = plan.blockCount();
  std::vector<Result> wave(
      static_cast<std::size_t>(std::min(plan.blocks_per_wave, std::max<std::uint64_t>(total, 1))));
  if (plan.first_block > total) {
    throw std::invalid_argument("runBlocks: first_block " + std::to_string(plan.first_block) +
                                " beyond the plan's " + std::to_string(total) + " blocks");
  }
  BlockRun run;
  run.blocks = plan.first_block;
  run.items = std::min(plan.items, plan.first_block * plan.block_size);
  for (std::uint64_t next = plan.first_block; next < total && !run.stopped;) {
    const std::uint64_t count = std::min<std::uint64_t>(wave.size(), total - next);
    workers.run(count, [&](std::uint64_t w, Workspace& workspace) {
      const std::uint64_t first = (next + w) * plan.block_size;
      evaluate(first, std::min(plan.block_size, plan.items - first), workspace,
               wave[static_cast<std::size_t>(w)]);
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
