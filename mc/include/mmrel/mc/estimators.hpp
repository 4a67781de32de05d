#pragma once
// Estimates of a probability from a count, with exact (Clopper-Pearson) and Wilson intervals, and
// verdicts of an estimate's interval against an analytic interval.
#include <cstdint>
#include <string>

#include "mmrel/core/system_bounds.hpp"

namespace mmrel::mc {

struct ProportionEstimate {
  std::uint64_t failures = 0;
  std::uint64_t samples = 0;
  double p = 0.0;               ///< failures / samples
  double standard_error = 0.0;  ///< sqrt(p (1 - p) / n)
  double confidence = 0.95;
  Interval clopper_pearson;  ///< exact: Boost.Math beta quantiles; never zero width
  Interval wilson;
  /// Half-width of the Clopper-Pearson interval relative to p (infinite when p = 0).
  double relativeHalfWidth() const;
};

/// Throws InputError for samples = 0, failures > samples, or confidence outside (0, 1).
ProportionEstimate estimateProportion(std::uint64_t failures, std::uint64_t samples, double confidence);

/// Exact two-sided Clopper-Pearson interval: [B(a/2; k, n-k+1), B(1-a/2; k+1, n-k)], with 0 / 1 at k = 0 / n.
Interval clopperPearson(std::uint64_t failures, std::uint64_t samples, double confidence);
Interval wilsonInterval(std::uint64_t failures, std::uint64_t samples, double confidence);

enum class Verdict { kInside, kOutside, kUndecided };
const char* toString(Verdict v);
/// inside: the estimate's interval lies within the analytic one; outside: they are disjoint;
/// undecided otherwise.
Verdict verdictOf(const Interval& estimate, const Interval& analytic);

/// The rho with Phi2(-beta_i, -beta_j; rho) = p_ij where beta = -Phi^-1(p) of the marginals.
/// NaN when a marginal is 0 or 1 or p_ij lies outside the attainable range [max(0, p_i + p_j - 1), min(p_i,
/// p_j)].
double impliedCorrelation(double p_i, double p_j, double p_ij);

}  // namespace mmrel::mc
