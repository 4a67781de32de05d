#pragma once
// The Monte Carlo verification engine: options in, summary out.
//
// Samples are processed in blocks of a fixed size; block b holds the samples
// [b * block_size, (b + 1) * block_size), and every random number is a pure function of
// (seed, sample, dimension) (see stream.hpp). Blocks run in parallel on TBB; their tallies are
// reduced in block order, in waves of a fixed number of blocks, so the summary is bit-identical for
// any thread count and memory does not grow with the sample count. Stopping rules are checked at
// block boundaries only.
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "mmrel/core/base/error.hpp"
#include "mmrel/mc/engine/process_group.hpp"
#include "mmrel/mc/engine/system.hpp"
#include "mmrel/mc/engine/tally.hpp"
#include "mmrel/mc/estimators/estimate.hpp"

namespace mmrel::mc {

struct SamplerProgress {
  std::uint64_t samples_done = 0;
  std::uint64_t samples_planned = 0;
  double seconds = 0.0;
  const char* unit = "samples";  ///< what done and planned count: "samples", or "figures" (is / subset)
};

/// A crude run's reduced state at a wave's end: the blocks [0, next_block) reduced into `tally` in
/// block order (with the stopping rule false at every boundary so far). Resuming from it
/// (SamplerOptions::resume_from) gives the uninterrupted run's numbers bit for bit.
struct SamplerCheckpoint {
  std::uint64_t next_block = 0;
  Tally tally;
};

struct SamplerOptions {
  std::uint64_t samples = 200'000'000;  ///< the sample count (the maximum with a target)
  std::uint64_t seed = 1;
  int threads = 0;  ///< 0: all cores
  double confidence = 0.95;
  /// Stop at the first block boundary where the Clopper-Pearson half-width of `target_quantity`
  /// relative to its estimate is <= this (0: off).
  double target_rel_halfwidth = 0.0;
  /// "series", "parallel", "system" (the general system), or a component name ("R1", "R2'" for a follower).
  /// Empty: "parallel" if the system has one, else "series".
  std::string target_quantity;
  /// Part of the reproducibility contract: the same seed and block size give the same numbers.
  std::uint64_t block_size = 1u << 16;
  /// Called after every wave from the calling thread.
  std::function<void(const SamplerProgress&)> progress;
  /// Polled after every wave; true ends the run with Interrupted (block_runner.hpp), or with
  /// report_when_interrupted the summary of the blocks so far (stop_reason kInterrupted; their
  /// intervals hold: the stop depends on the clock, not on the samples).
  InterruptCheck interrupted;
  bool report_when_interrupted = false;
  /// Called after every wave from the calling thread, before `interrupted`, with the state so far:
  /// what a checkpoint stores.
  std::function<void(const SamplerCheckpoint&)> checkpoint;
  /// Continue the run a checkpoint came from (the same system, seed, samples, block size and target;
  /// the thread count may differ). Empty: from the first block.
  std::optional<SamplerCheckpoint> resume_from;
  /// The processes the blocks are spread over (MPI ranks, mmrel/mc/mpi.hpp): every process calls
  /// runSampler with the same options and gets the same summary, that of one process bit for bit
  /// (its timing and spread fields aside). Null: this process alone.
  std::shared_ptr<const ProcessGroup> processes;
  /// Also the score-function sensitivities of every figure from the same samples (the estimates'
  /// `sensitivities`): the kernel sums each failing sample's input scores. Not for clearances that
  /// change in time.
  bool sampled_sensitivities = false;

  /// Empty if valid, else the violated constraint, naming the option and the value.
  Validation validationError() const;
  bool isValid() const { return !validationError(); }
};

struct ComponentEstimate {
  std::string name;
  Estimate pf;
  double mean_g = 0.0, sd_g = 0.0;  ///< sample moments of g = delta - eps
  /// With SamplerOptions::sampled_sensitivities: dPf/dsigma of every active input of the arm.
  std::vector<SampledSensitivity> sensitivities;
};

struct PairEstimate {
  int first = 0, second = 0;  ///< component indices
  Estimate pf;
  double rho_implied = 0.0;    ///< from Phi2(-beta_i, -beta_j; rho) = P_ij with the sampled marginals
  double g_correlation = 0.0;  ///< sample correlation of g_i and g_j
  std::vector<SampledSensitivity> sensitivities;  ///< as ComponentEstimate's, over both arms
};

struct SystemEstimate {
  std::string name;
  FigureKind kind = FigureKind::kSeries;
  Estimate estimate;
  std::vector<SampledSensitivity> sensitivities;  ///< as ComponentEstimate's, over the system's arms
};

struct SamplerSummary {
  SamplerOptions options;     ///< as asked
  std::uint64_t samples = 0;  ///< used
  std::uint64_t blocks = 0;
  int threads_given = 0;  ///< the option
  int threads_used = 0;   ///< the worker count that ran (per process)
  SpreadSummary spread;   ///< the processes and the exchanges of the blocks' results
  double seconds = 0.0;
  double samples_per_second = 0.0;
  double arm_samples_per_second = 0.0;  ///< samples x components per second, all processes together
  StopReason stop_reason = StopReason::kSamples;
  std::string target_quantity;  ///< the quantity the target applied to, if any
  Tally tally;
  std::vector<ComponentEstimate> components;
  std::vector<PairEstimate> pairs;
  std::vector<SystemEstimate> systems;  ///< per VerificationSystem::systems entry, in its order

  /// The estimate of the system of that kind (kSeries, kParallel, kSystem), or nullptr.
  const Estimate* systemEstimate(FigureKind kind) const;
  const SystemEstimate* systemOf(FigureKind kind) const;
};

/// Runs the sampler. Throws InputError for invalid options or system.
SamplerSummary runSampler(const VerificationSystem& system, const SamplerOptions& options);

/// The position error |e| (mm) of one component in each of the samples [0, out.size()) of the crude
/// sampler's stream for `seed` (BatchedKernel::errorNorms): the numbers runSampler compares with
/// delta, so the count of |e| > delta is its failure count for the same seed and samples. Parallel
/// over blocks; the values do not depend on the thread count. Throws InputError for a component
/// outside the system, Interrupted when `interrupted` says so. `deviations`, if not empty, receives
/// out.size() rows of the arm's 3n sampled deviations (BatchedKernel::errorNorms).
void sampleErrorNorms(const VerificationSystem& system, int component, std::uint64_t seed,
                      std::span<double> out, int threads = 0, const InterruptCheck& interrupted = {},
                      std::span<double> deviations = {});

}  // namespace mmrel::mc
