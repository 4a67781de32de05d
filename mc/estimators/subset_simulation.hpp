#pragma once
// Subset simulation (Au & Beck 2001, Probabilistic Engineering Mechanics 16:263-277): a small failure
// probability P(g(U) <= 0), U ~ N(0, I_n), as the product of conditional probabilities of nested
// intermediate events F_i = {g(U) <= b_i}, b_1 > b_2 > ... > b_m = 0, each estimated from N samples.
//
// Level 0 is direct Monte Carlo. At each level the samples are sorted by g (ties by sample index), the
// next threshold b is the mean of the (p0 N)-th and (p0 N + 1)-th smallest g, and the p0 N smallest
// samples seed p0 N Markov chains of length 1 / p0 (the seed included) whose stationary distribution
// is N(0, I) conditioned on g <= b. The run stops at the first level where at least p0 N samples fail
// (g <= 0); that level contributes the fraction of failed samples.
//
// Reproducibility: every random number is a pure function of (seed, level, chain, step, dimension)
// (see stream.hpp), chains run in parallel on TBB, and every reduction runs in a fixed order, so the
// summary is bit-identical for any thread count.
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "mmrel/core/base/error.hpp"
#include "mmrel/core/form/limit_state.hpp"
#include "mmrel/mc/engine/process_group.hpp"
#include "mmrel/mc/engine/run_control.hpp"
#include "mmrel/mc/estimators/estimate.hpp"

namespace mmrel::mc {

/// The Markov chain move of subset simulation (SubsetOptions::proposal).
enum class SubsetProposal { kConditionalNormal, kModifiedMetropolis };
constexpr std::array<Named<SubsetProposal>, 2> nameTable(SubsetProposal) {
  return {{{SubsetProposal::kConditionalNormal, "conditional-normal"},
           {SubsetProposal::kModifiedMetropolis, "modified-metropolis"}}};
}

struct SubsetOptions {
  std::uint64_t samples_per_level = 10000;  ///< N
  /// p0, the target conditional probability of each intermediate level. samples_per_level x
  /// level_probability (the chain count) must be an integer >= 1 that divides samples_per_level
  /// (so every chain has the same length 1 / p0 >= 2).
  double level_probability = 0.1;
  int max_levels = 30;  ///< levels including level 0 (direct Monte Carlo)
  /// The Markov chain move:
  ///  kConditionalNormal: u' = r u + sqrt(1 - r^2) xi, xi ~ N(0, I), accepted iff g(u') <= b. The
  ///    move is reversible with respect to N(0, I), so accepting on the threshold alone leaves the
  ///    conditional normal invariant (Papaioannou et al. 2015, Probabilistic Engineering Mechanics
  ///    41:89-103, "conditional sampling").
  ///  kModifiedMetropolis: Au & Beck's component-wise Metropolis (Sect. 4): each component moves by
  ///    a N(0, proposal_spread^2) step accepted with probability min(1, phi(u'_k) / phi(u_k)); the
  ///    candidate is then accepted iff g <= b.
  SubsetProposal proposal = SubsetProposal::kConditionalNormal;
  double proposal_correlation = 0.8;  ///< r of kConditionalNormal, in [0, 1)
  double proposal_spread = 1.0;       ///< step standard deviation of kModifiedMetropolis, > 0
  double confidence = 0.95;           ///< of the estimate's interval

  /// Empty if valid, else the violated constraint, naming the option and the value.
  Validation validationError() const;
  bool isValid() const { return !validationError(); }
};

/// Runs subset simulation: the estimate p (the product of the levels' conditional probabilities) with
/// cov = Au-Beck's bound with fully correlated levels and the interval p (1 +- z cov) at
/// options.confidence, reliable when p > 0 and cov is finite and positive; its levels in SubsetDetail.
/// It stops at kFailureLevel when the last level had >= p0 N failed samples, else at kMaxLevels (the
/// last level then contributes its failed fraction, possibly 0, and p is a rough estimate). Throws
/// InputError for invalid options, a limit state of dimension < 1, or a g that returns NaN.
Estimate runSubsetSimulation(const LimitState& g, const SubsetOptions& options, const RunControl& run = {});

}  // namespace mmrel::mc
