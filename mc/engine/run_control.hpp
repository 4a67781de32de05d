#pragma once
// How a run is carried out, apart from what it computes (its options): the stream's seed, the threads
// and processes it is spread over, and the caller's hooks (progress, interrupt, checkpoints). verify()
// and every estimator take one beside their options. Any thread or process count gives the same
// numbers; the hooks change when a run reports or stops, never a number.
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>

#include "mmrel/core/base/error.hpp"
#include "mmrel/mc/engine/process_group.hpp"
#include "mmrel/mc/engine/tally.hpp"

namespace mmrel::mc {

struct SamplerProgress {
  std::uint64_t samples_done = 0;
  std::uint64_t samples_planned = 0;
  double seconds = 0.0;
  const char* unit = "samples";  ///< what done and planned count: "samples", or "figures" (is / subset)
};

/// A crude run's reduced state at a wave's end: the blocks [0, next_block) reduced into `tally` in
/// block order (with the stopping rule false at every boundary so far). Resuming from it
/// (RunControl::resume) gives the uninterrupted run's numbers bit for bit.
struct SamplerCheckpoint {
  std::uint64_t next_block = 0;
  Tally tally;
};

struct RunControl {
  /// Every random number is a pure function of (seed, sample, dimension).
  std::uint64_t seed = 1;
  int threads = 0;  ///< 0: all cores; workers are capped at the machine's
  /// The processes the blocks are spread over (MPI ranks, mmrel/mc/mpi/mpi.hpp): every process calls
  /// with the same options and control and gets the same result, that of one process bit for bit (its
  /// timing and spread fields aside). Null: this process alone.
  std::shared_ptr<const ProcessGroup> processes;
  /// Called from the calling thread: crude after every wave of blocks (samples done and planned);
  /// verify()'s is / subset after every figure (figures done and planned), and a task's analysis after
  /// every 64 of its units of work ("analysis steps": a path's step, a pair of steps, a step's systems).
  std::function<void(const SamplerProgress&)> progress;
  /// Polled from the calling thread after every wave; true ends the run at that block boundary with
  /// mmrel::Interrupted, no worker left running (crude with report_when_interrupted: a partial result).
  InterruptCheck interrupted;
  /// crude: an interrupt ends the run with the result of the blocks sampled so far (stop reason
  /// kInterrupted; its intervals hold: the stop depends on the clock, not on the samples).
  bool report_when_interrupted = false;
  /// crude: called after every wave, before `interrupted`, with the run's state (what a checkpoint
  /// file stores).
  std::function<void(const SamplerCheckpoint&)> checkpoint;
  /// crude: continue the run this state came from (the same system, seed and options; the thread
  /// count may differ). Empty: from the first block.
  std::optional<SamplerCheckpoint> resume;

  /// A run of that seed on that many threads, without hooks.
  static RunControl of(std::uint64_t seed, int threads = 0) {
    RunControl run;
    run.seed = seed;
    run.threads = threads;
    return run;
  }

  /// The violated constraint, if any: threads >= 0.
  Validation validationError() const;
  /// The same seed, threads, processes and interrupt check without the progress and checkpoint hooks:
  /// a run inside a run (a task's crude run, one figure of a rare-event run).
  RunControl withoutHooks() const;
};

}  // namespace mmrel::mc
