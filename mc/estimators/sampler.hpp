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
#include "mmrel/mc/engine/run_control.hpp"
#include "mmrel/mc/engine/system.hpp"
#include "mmrel/mc/engine/tally.hpp"
#include "mmrel/mc/estimators/estimate.hpp"

namespace mmrel::mc {

/// What a crude run samples, apart from the interval's confidence (SamplerOptions) and how it runs
/// (RunControl): verify() holds these as VerifyOptions::crude.
inline constexpr std::uint64_t kDefaultCrudeSamples = 200'000'000;

struct CrudeSettings {
  std::uint64_t samples = kDefaultCrudeSamples;  ///< the sample count (the maximum with a target)
  /// Stop at the first block boundary where the Clopper-Pearson half-width of `target` relative to its
  /// estimate is <= this (0: off).
  double target_rel_halfwidth = 0.0;
  /// "series", "parallel", "system" (the general system), or a component name ("R1", "R2'" for a
  /// follower). Empty: "parallel" if the system has one, else "series".
  std::string target;
  /// Part of the reproducibility contract: the same seed and block size give the same numbers.
  std::uint64_t block_size = 1u << 16;
  /// Also the score-function sensitivities of every figure from the same samples (the estimates'
  /// `sensitivities`): the kernel sums each failing sample's input scores. Not for clearances that
  /// change in time.
  bool sampled_sensitivities = false;

  Validation validationError() const;
};

struct SamplerOptions : CrudeSettings {
  double confidence = 0.95;

  /// The violated constraint, naming the option and the value; nothing if valid.
  Validation validationError() const;
  bool isValid() const { return !validationError(); }
};

struct SamplerSummary {
  SamplerOptions options;     ///< as asked
  std::uint64_t seed = 1;     ///< RunControl::seed
  std::uint64_t samples = 0;  ///< used
  std::uint64_t blocks = 0;
  int threads_given = 0;  ///< RunControl::threads
  int threads_used = 0;   ///< the worker count that ran (per process)
  SpreadSummary spread;   ///< the processes and the exchanges of the blocks' results
  double seconds = 0.0;
  double samples_per_second = 0.0;
  double arm_samples_per_second = 0.0;  ///< samples x components per second, all processes together
  StopReason stop_reason = StopReason::kSamples;
  std::string target;  ///< the quantity the target applied to, if any
  Tally tally;
  /// Every figure the run estimated (figuresOf): the components, the counted pairs, then the systems;
  /// and each one's estimate, in the same order (each with its CrudeDetail).
  std::vector<System> figures;
  std::vector<Estimate> estimates;
  std::size_t component_count = 0, pair_count = 0;

  const Estimate& component(std::size_t c) const { return estimates.at(c); }
  const Estimate& pair(std::size_t p) const { return estimates.at(component_count + p); }
  /// The estimate of VerificationSystem::systems[s].
  const Estimate& system(std::size_t s) const { return estimates.at(component_count + pair_count + s); }
  /// The estimate of the first system of that kind and scope, or nullptr.
  const Estimate* find(SystemKind kind, TaskScope scope = TaskScope::kAtStep) const;
};

/// Runs the sampler. Throws InputError for invalid options, control or system.
SamplerSummary runSampler(const VerificationSystem& system, const SamplerOptions& options,
                          const RunControl& run = {});

/// The position error |e| (mm) of one component in each of the samples [0, out.size()) of the crude
/// sampler's stream for run.seed (BatchedKernel::errorNorms): the numbers runSampler compares with
/// delta, so the count of |e| > delta is its failure count for the same seed and samples. Parallel
/// over blocks (run.threads); the values do not depend on the thread count. Throws InputError for a
/// component outside the system, Interrupted when run.interrupted says so. `deviations`, if not
/// empty, receives out.size() rows of the arm's 3n sampled deviations (BatchedKernel::errorNorms).
void sampleErrorNorms(const VerificationSystem& system, int component, std::span<double> out,
                      const RunControl& run = {}, std::span<double> deviations = {});

}  // namespace mmrel::mc
