#pragma once
// The one deterministic block loop of the sampling estimators (the crude kernel, importance sampling,
// subset simulation's levels). The items [0, items) (samples, or chains) are cut into blocks of a
// fixed size; block b holds [b * block_size, min((b + 1) * block_size, items)). Waves of a fixed
// number of blocks run in parallel; the blocks' results are reduced in block order, and a stopping
// rule is checked at each block boundary. Since every random number is a pure function of (seed,
// sample, dimension), the outcome depends on the plan alone: not on the thread count, the
// scheduling, or which process ran which block (a ProcessGroup: each process evaluates a share of
// every wave, sized to the processes' measured rates, and every process reduces all of the wave's
// blocks in block order).
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <exception>
#include <functional>
#include <span>
#include <stdexcept>
#include <string>
#include <thread>
#include <type_traits>
#include <vector>

#include "mmrel/core/base/error.hpp"
#include "mmrel/mc/engine/process_group.hpp"

#include <tbb/enumerable_thread_specific.h>
#include <tbb/info.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

namespace mmrel::mc {

/// The threads that run for `threads` asked (0: the machine's): at least 1, at most the machine's
/// concurrency (TBB runs no more).
inline int threadsOnThisMachine(int threads) {
  const int machine = std::max(1, tbb::info::default_concurrency());
  return threads > 0 ? std::min(threads, machine) : machine;
}

struct BlockPlan {
  std::uint64_t items = 0;
  std::uint64_t block_size = 1;  ///< part of the reproducibility contract
  /// Per process: a wave of a group of n processes holds n times as many blocks. The wave decides when
  /// progress, checkpoints and interrupts happen, not the numbers (blocks are reduced in block order
  /// and the stopping rule is checked at every block boundary).
  std::uint64_t blocks_per_wave = 64;
  int threads = 0;  ///< 0: all cores
  /// A resumed run's first block: the blocks before it were reduced by an earlier run (their
  /// result is the caller's); the blocks from it on are the ones an uninterrupted run would reduce.
  std::uint64_t first_block = 0;
  /// The processes the waves are spread over (nullptr: this process alone). Only for results that
  /// carry the whole outcome of a block (appendBlockBytes / readBlockBytes), not side effects.
  const ProcessGroup* processes = nullptr;
  /// An interrupt ends the run by returning it (BlockRun::interrupted), not by throwing Interrupted.
  bool return_when_interrupted = false;

  std::uint64_t blockCount() const {
    return block_size == 0 ? 0 : items / block_size + (items % block_size != 0 ? 1 : 0);
  }
  /// The number of workers that run: threadsOnThisMachine, capped by the blocks of the largest wave (a
  /// wave of w blocks keeps at most w workers busy). A function of the plan and the machine, never of
  /// scheduling.
  int workers() const {
    const std::uint64_t widest = std::min(blocks_per_wave, std::max<std::uint64_t>(1, blockCount()));
    return static_cast<int>(std::min(static_cast<std::uint64_t>(threadsOnThisMachine(threads)), widest));
  }
};

struct BlockRun {
  std::uint64_t blocks = 0;  ///< blocks reduced, from block 0 (a resumed run's earlier ones included)
  std::uint64_t items = 0;   ///< items in those blocks
  bool stopped = false;      ///< the stopping rule ended the run (possibly at the last block)
  bool interrupted = false;  ///< the interrupt check ended it (BlockPlan::return_when_interrupted)
  SpreadSummary spread;      ///< over plan.processes
};

/// A block's result as bytes, for the exchange between processes: a trivially copyable result as it
/// is; other results provide overloads of their own (Tally: kernel.hpp).
template <class Result>
requires std::is_trivially_copyable_v<Result>
void appendBlockBytes(const Result& result, std::vector<std::byte>& out) {
  const auto* bytes = reinterpret_cast<const std::byte*>(&result);
  out.insert(out.end(), bytes, bytes + sizeof(Result));
}
/// Reads a result written by appendBlockBytes from the front of `in`; returns the rest.
template <class Result>
requires std::is_trivially_copyable_v<Result> std::span<const std::byte> readBlockBytes(
    std::span<const std::byte> in, Result& result) {
  if (in.size() < sizeof(Result)) throw std::runtime_error("readBlockBytes: a truncated block result");
  std::memcpy(&result, in.data(), sizeof(Result));
  return in.subspan(sizeof(Result));
}
/// A vector of trivially copyable values: its length, then its values as their bit patterns (the parts
/// of a result that is not trivially copyable itself).
template <class T>
requires std::is_trivially_copyable_v<T>
void appendBlockBytes(const std::vector<T>& values, std::vector<std::byte>& out) {
  appendBlockBytes(static_cast<std::uint64_t>(values.size()), out);
  const auto* data = reinterpret_cast<const std::byte*>(values.data());
  out.insert(out.end(), data, data + values.size() * sizeof(T));
}
template <class T>
requires std::is_trivially_copyable_v<T> std::span<const std::byte> readBlockBytes(
    std::span<const std::byte> in, std::vector<T>& values) {
  std::uint64_t n = 0;
  in = readBlockBytes(in, n);
  if (n > in.size() / sizeof(T)) throw std::runtime_error("readBlockBytes: a truncated block result");
  values.resize(static_cast<std::size_t>(n));
  if (n != 0) std::memcpy(values.data(), in.data(), static_cast<std::size_t>(n) * sizeof(T));
  return in.subspan(static_cast<std::size_t>(n) * sizeof(T));
}

#ifdef MMREL_STD_THREADS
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

namespace block_detail {

/// Blocks [begin, end) of a wave.
struct WaveShare {
  std::uint64_t begin = 0, end = 0;
};

/// Process `rank`'s share of a wave of `count` blocks: consecutive ranges in rank order, at least one
/// block each where the wave has enough (so every rate stays measured), the rest in proportion to
/// the processes' measured rates (blocks per second); the same on every process.
inline WaveShare shareOf(const std::vector<double>& rates, int rank, std::uint64_t count) {
  const auto ranks = static_cast<std::uint64_t>(rates.size());
  const std::uint64_t least = count >= ranks ? 1 : 0;
  double total = 0.0;
  for (double r : rates) total += r;
  auto boundary = [&](std::uint64_t k) {
    if (k == ranks) return count;
    double before = 0.0;
    for (std::uint64_t i = 0; i < k; ++i) before += rates[i];
    const double rest = static_cast<double>(count - least * ranks);
    return std::min(count, least * k + static_cast<std::uint64_t>(std::llround(rest * (before / total))));
  };
  const auto k = static_cast<std::uint64_t>(rank);
  return {boundary(k), boundary(k + 1)};
}

/// A message of the exchanges: a trivially copyable header, then a text (an error) or other bytes.
template <class Header>
std::vector<std::byte> messageOf(const Header& header, const std::string& text = {}) {
  std::vector<std::byte> bytes(sizeof header);
  std::memcpy(bytes.data(), &header, sizeof header);
  const auto* chars = reinterpret_cast<const std::byte*>(text.data());
  if (!text.empty()) bytes.insert(bytes.end(), chars, chars + text.size());  // (GCC 12 -Warray-bounds)
  return bytes;
}

/// The header of process `rank`'s message; its text ends every process with RankFailed if `failed`.
template <class Header>
Header headerOf(const std::vector<std::byte>& from, int rank) {
  Header header;
  if (from.size() < sizeof header) throw std::runtime_error("runBlocks: a malformed message of the exchange");
  std::memcpy(&header, from.data(), sizeof header);
  if (header.failed != 0)
    throw RankFailed(rank, std::string(reinterpret_cast<const char*>(from.data()) + sizeof header,
                                       from.size() - sizeof header));
  return header;
}

/// What a process reports after evaluating its share, ahead of its blocks' bytes (or its error).
struct ShareReport {
  std::uint32_t failed = 0;
  double seconds = 0.0;  ///< evaluating the share
};

/// Evaluates this process's share of the wave and exchanges every share's results, so that `wave`
/// holds every block's on every process; updates the measured rates. An exception in any process's
/// share ends the run on every process with RankFailed (the first failed rank's, in rank order).
/// Returns the seconds this process spent in the exchange.
template <class Result, class EvaluateShare>
double exchangeWave(const ProcessGroup& group, std::uint64_t count, const EvaluateShare& evaluate_share,
                    std::vector<Result>& wave, std::vector<double>& rates, BlockRun& run) {
  using Clock = std::chrono::steady_clock;
  std::vector<WaveShare> shares;
  for (int k = 0; k < group.size(); ++k) shares.push_back(shareOf(rates, k, count));
  const WaveShare mine = shares[static_cast<std::size_t>(group.rank())];
  ShareReport report;
  std::string error;
  const auto started = Clock::now();
  try {
    evaluate_share(mine);
  } catch (const std::exception& e) {
    report.failed = 1;
    error = e.what();
  }
  report.seconds = std::chrono::duration<double>(Clock::now() - started).count();
  std::vector<std::byte> bytes = messageOf(report, error);
  if (report.failed == 0)
    for (std::uint64_t b = mine.begin; b < mine.end; ++b) appendBlockBytes(wave[b], bytes);
  const auto exchange_started = Clock::now();
  const std::vector<std::vector<std::byte>> all = group.allGather(bytes);
  const double exchange_seconds = std::chrono::duration<double>(Clock::now() - exchange_started).count();
  run.spread.exchange_seconds += exchange_seconds;
  ++run.spread.exchanges;
  std::vector<ShareReport> reports;  // every failure is known before any block is read
  for (int k = 0; k < group.size(); ++k) {
    run.spread.exchanged_bytes += all[static_cast<std::size_t>(k)].size();
    reports.push_back(headerOf<ShareReport>(all[static_cast<std::size_t>(k)], k));
  }
  for (int k = 0; k < group.size(); ++k) {
    const WaveShare share = shares[static_cast<std::size_t>(k)];
    const double seconds = reports[static_cast<std::size_t>(k)].seconds;
    if (share.end > share.begin && seconds > 0.0)
      rates[static_cast<std::size_t>(k)] = static_cast<double>(share.end - share.begin) / seconds;
    if (k == group.rank()) continue;
    std::span<const std::byte> rest =
        std::span(all[static_cast<std::size_t>(k)]).subspan(sizeof(ShareReport));
    for (std::uint64_t b = share.begin; b < share.end; ++b) rest = readBlockBytes(rest, wave[b]);
  }
  return exchange_seconds;
}

/// After a wave (collective): whether any process was interrupted. Each process also tells the time
/// it spent in the wave's exchange; the least of them (the last process to arrive waits for nobody)
/// is the exchange's own cost, added to run.spread.reduction_seconds. A process whose after-wave
/// callbacks threw (`error` not empty) ends every process with RankFailed.
inline bool agreeAfterWave(const ProcessGroup& group, bool interrupted, double exchange_seconds,
                           const std::string& error, BlockRun& run) {
  struct AfterWave {
    std::uint32_t interrupted = 0, failed = 0;
    double exchange_seconds = 0.0;
  } mine{interrupted ? 1u : 0u, error.empty() ? 0u : 1u, exchange_seconds};
  bool any = false;
  double least = exchange_seconds;
  const std::vector<std::vector<std::byte>> all = group.allGather(messageOf(mine, error));
  for (std::size_t k = 0; k < all.size(); ++k) {
    const AfterWave theirs = headerOf<AfterWave>(all[k], static_cast<int>(k));
    any = any || theirs.interrupted != 0;
    least = std::min(least, theirs.exchange_seconds);
  }
  run.spread.reduction_seconds += least;
  return any;
}

/// Collective: every process must hold the same bytes (its part of a collective decision); throws on
/// every process, naming the first that differs, so that none goes on to wait in an exchange the
/// others skip. The message reads "<where>: rank K <what> than rank R (<why>)".
inline void agreeOnBytes(const ProcessGroup& group, std::span<const std::byte> mine, const std::string& where,
                         const std::string& what, const std::string& why) {
  const std::vector<std::vector<std::byte>> all = group.allGather(mine);
  for (std::size_t k = 0; k < all.size(); ++k) {
    if (all[k].size() != mine.size() || std::memcmp(all[k].data(), mine.data(), mine.size()) != 0)
      throw std::runtime_error(where + ": rank " + std::to_string(k) + " " + what + " than rank " +
                               std::to_string(group.rank()) + " (" + why + ")");
  }
}

/// Collective: every process must run the same plan (the same items, block size, wave and first
/// block), or their exchanges would not match; a difference ends every process with an error.
inline void agreeOnPlan(const ProcessGroup& group, const BlockPlan& plan) {
  const std::uint64_t mine[4] = {plan.items, plan.block_size, plan.blocks_per_wave, plan.first_block};
  agreeOnBytes(group, std::as_bytes(std::span(mine)), "runBlocks", "runs another plan",
               "items, block size, wave or first block differ: a resumed checkpoint that not every rank "
               "sees the same?");
}

}  // namespace block_detail

/// Runs the plan. `make_workspace()` makes one Workspace per worker (allocated once, reused);
/// `evaluate(first, count, workspace, result)` overwrites `result` with the block's; `reduce(result)`
/// is called in block order and returns true to stop at that block boundary; `after_wave(items)` is
/// called from the calling thread after each wave with the items reduced so far; then `interrupted()`,
/// and if it returns true the run ends by throwing Interrupted (the wave's workers have finished), or
/// by returning with `interrupted` set (BlockPlan::return_when_interrupted).
/// With plan.processes, every process calls runBlocks with the same plan and callbacks; `reduce` and
/// `after_wave` see every block on every process, and one process's interrupt stops them all.
template <class Result, class Workspace>
BlockRun runBlocks(const BlockPlan& plan, const std::function<Workspace()>& make_workspace,
                   const std::function<void(std::uint64_t, std::uint64_t, Workspace&, Result&)>& evaluate,
                   const std::function<bool(const Result&)>& reduce,
                   const std::function<void(std::uint64_t)>& after_wave = {},
                   const InterruptCheck& interrupted = {}) {
  if (plan.processes != nullptr) block_detail::agreeOnPlan(*plan.processes, plan);  // before any throw
  if (plan.block_size == 0 || plan.blocks_per_wave == 0)
    throw std::invalid_argument("runBlocks: block_size and blocks_per_wave must be >= 1");
  WaveWorkers<Result, Workspace> workers(plan.workers(), make_workspace);
  const std::uint64_t total = plan.blockCount();
  const std::uint64_t per_wave =
      plan.blocks_per_wave * static_cast<std::uint64_t>(plan.processes ? plan.processes->size() : 1);
  std::vector<Result> wave(static_cast<std::size_t>(std::min(per_wave, std::max<std::uint64_t>(total, 1))));
  if (plan.first_block > total) {
    throw std::invalid_argument("runBlocks: first_block " + std::to_string(plan.first_block) +
                                " beyond the plan's " + std::to_string(total) + " blocks");
  }
  BlockRun run;
  run.spread.ranks = plan.processes ? plan.processes->size() : 1;
  run.blocks = plan.first_block;
  run.items = std::min(plan.items, plan.first_block * plan.block_size);
  std::vector<double> rates(plan.processes ? static_cast<std::size_t>(plan.processes->size()) : 1, 1.0);
  for (std::uint64_t next = plan.first_block; next < total && !run.stopped;) {
    const std::uint64_t count = std::min<std::uint64_t>(wave.size(), total - next);
    auto evaluate_share = [&](block_detail::WaveShare share) {
      workers.run(share.end - share.begin, [&](std::uint64_t w, Workspace& workspace) {
        const std::uint64_t b = share.begin + w;
        const std::uint64_t first = (next + b) * plan.block_size;
        evaluate(first, std::min(plan.block_size, plan.items - first), workspace,
                 wave[static_cast<std::size_t>(b)]);
      });
    };
    double exchange_seconds = 0.0;
    if (plan.processes != nullptr) {
      exchange_seconds = block_detail::exchangeWave(*plan.processes, count, evaluate_share, wave, rates, run);
    } else {
      evaluate_share({0, count});
    }
    for (std::uint64_t w = 0; w < count && !run.stopped; ++w) {
      const std::uint64_t first = (next + w) * plan.block_size;
      run.items += std::min(plan.block_size, plan.items - first);
      ++run.blocks;
      run.stopped = reduce(wave[static_cast<std::size_t>(w)]);
    }
    next += count;
    // Spread, every process stops at the same block boundary when any one of them is interrupted,
    // and ends with the error of any one whose callbacks threw (a checkpoint write on rank 0 alone).
    bool stop = false;
    std::string error;
    try {
      if (after_wave) after_wave(run.items);
      stop = interrupted && interrupted();
    } catch (const std::exception& e) {
      if (plan.processes == nullptr) throw;
      error = e.what();
    }
    if (plan.processes != nullptr)
      stop = block_detail::agreeAfterWave(*plan.processes, stop, exchange_seconds, error, run);
    if (stop && plan.return_when_interrupted) {
      run.interrupted = !run.stopped && next < total;  // a finished run is not a partial one
      break;
    }
    if (stop)
      throw Interrupted("interrupted after " + std::to_string(run.items) + " of " +
                        std::to_string(plan.items));
  }
  return run;
}

}  // namespace mmrel::mc
