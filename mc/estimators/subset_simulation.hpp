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

  /// Empty if valid, else the violated constraint, naming the option and the value.
  Validation validationError() const;
  bool isValid() const { return !validationError(); }
};

/// One level's samples (level 0: direct Monte Carlo; level i >= 1: the chains conditioned on g <= the
/// previous level's threshold).
struct SubsetLevel {
  /// The threshold this level's samples define: b_{i+1} for an intermediate level, 0 for the last.
  double threshold = 0.0;
  /// P(F_{i+1} | F_i): level_probability for an intermediate level (F_{i+1} is the p0 N samples
  /// selected as seeds, also when repeated g values tie at the threshold), the fraction of samples
  /// with g <= 0 for the last.
  double conditional_probability = 0.0;
  /// gamma_i of Au & Beck Eq. 29, from the estimated autocorrelation of the indicator g <= threshold
  /// along the chains (Eqs. 27-28). 0 for level 0 (independent samples).
  double gamma = 0.0;
  /// delta_i = sqrt((1 - p_i) / (p_i N) (1 + gamma_i)) (Au & Beck Eq. 25, 29).
  double cov = 0.0;
  /// Accepted chain moves / proposed moves of the chains that produced this level; 1 for level 0.
  double acceptance_rate = 1.0;
  std::uint64_t failures = 0;  ///< samples in F_{i+1}: p0 N, or those with g <= 0 for the last level
};

struct SubsetSummary {
  SubsetOptions options;  ///< as asked
  double pf = 0.0;        ///< the product of the levels' conditional probabilities
  /// sqrt(sum_i delta_i^2): the c.o.v. of Au & Beck Sect. 5 when the correlation between the levels'
  /// estimates (through the seeds they share) is neglected, so it can understate the true c.o.v.
  double cov = 0.0;
  /// sum_i delta_i: Au & Beck's bound delta^2 <= sum_ij delta_i delta_j, the c.o.v. if the levels'
  /// estimates were fully correlated.
  double cov_upper = 0.0;
  std::vector<SubsetLevel> levels;
  std::uint64_t chains_per_level = 0;  ///< p0 N
  std::uint64_t evaluations = 0;       ///< calls of g (seeds are not re-evaluated)
  int threads_given = 0;               ///< RunControl::threads
  int threads_used = 0;                ///< the worker count that ran (per process)
  int ranks = 1;                       ///< the processes (RunControl::processes)
  double seconds = 0.0;
  /// "failure level reached" if the last level had >= p0 N failed samples, else "max_levels" (the
  /// last level then contributes its failed fraction, possibly 0, and pf is a rough estimate).
  StopReason stop_reason = StopReason::kMaxLevels;
};

/// Runs subset simulation. Throws InputError for invalid options, a limit state of dimension < 1, or a
/// g that returns NaN.
SubsetSummary runSubsetSimulation(const LimitState& g, const SubsetOptions& options,
                                  const RunControl& run = {});

}  // namespace mmrel::mc
