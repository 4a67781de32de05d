#pragma once
// One estimate of a probability, whatever estimator made it (crude Monte Carlo, importance sampling,
// subset simulation), and the one rule that checks it against an analytic value or interval.
#include <array>
#include <cstdint>
#include <optional>
#include <string_view>

#include "mmrel/core/base/names.hpp"
#include "mmrel/core/bounds/system_bounds.hpp"

namespace mmrel::mc {

/// kAuto is a choice, not an estimator: verify() resolves it (verify.hpp) and no estimate carries it.
enum class Estimator { kAuto, kCrude, kImportanceSampling, kSubsetSimulation };
constexpr std::array<Named<Estimator>, 4> nameTable(Estimator) {
  return {{{Estimator::kCrude, "crude"},
           {Estimator::kImportanceSampling, "is"},
           {Estimator::kSubsetSimulation, "subset"},
           {Estimator::kAuto, "auto"}}};
}

struct Estimate {
  Estimator estimator = Estimator::kCrude;
  double p = 0.0;
  double standard_error = 0.0;
  /// crude: Clopper-Pearson (exact, never zero width); is: the normal interval; subset:
  /// p (1 +- z cov), cov = Au-Beck's bound with fully correlated levels.
  Interval interval;
  double confidence = 0.95;
  std::uint64_t samples = 0;      ///< samples drawn (subset: every level's)
  std::uint64_t failures = 0;     ///< samples in the failure domain (subset: of the last level)
  std::uint64_t evaluations = 0;  ///< limit-state evaluations
  double cov = 0.0;               ///< standard_error / p; infinite at p = 0
  double ess = 0.0;               ///< effective sample size: crude the samples, is Kish's; NaN for subset
  /// Whether the interval can carry a verdict. Crude: always (the interval is exact). is: at least
  /// kMinFailuresForVerdict samples in the failure domain and a finite, positive standard error (the
  /// normal interval of a handful of weighted failures understates the error); subset: p > 0 and a
  /// finite, positive cov.
  bool reliable = false;
  std::optional<Interval> wilson;  ///< crude only

  /// Half-width of the interval relative to p (infinite when p = 0).
  double relativeHalfWidth() const;
};

inline constexpr std::uint64_t kMinFailuresForVerdict = 30;

/// The crude estimate from a count. Throws InputError for samples = 0, failures > samples, or
/// confidence outside (0, 1).
Estimate crudeEstimate(std::uint64_t failures, std::uint64_t samples, double confidence);

/// Exact two-sided Clopper-Pearson interval: [B(a/2; k, n-k+1), B(1-a/2; k+1, n-k)], with 0 / 1 at k = 0 / n.
Interval clopperPearson(std::uint64_t failures, std::uint64_t samples, double confidence);
Interval wilsonInterval(std::uint64_t failures, std::uint64_t samples, double confidence);

/// Why a sampling run stopped: crude at the sample count or the relative half-width target; importance
/// sampling at the target CoV or the sample limit; subset simulation at the failure level or the level
/// limit.
/// Why a run stopped; kInterrupted: its caller's interrupt check, with the blocks reduced so far
/// (SamplerOptions::report_when_interrupted).
enum class StopReason { kSamples, kTarget, kTargetCov, kMaxSamples, kFailureLevel, kMaxLevels, kInterrupted };
constexpr std::array<Named<StopReason>, 7> nameTable(StopReason) {
  return {{{StopReason::kSamples, "samples"},
           {StopReason::kTarget, "target"},
           {StopReason::kTargetCov, "target_cov"},
           {StopReason::kMaxSamples, "max_samples"},
           {StopReason::kFailureLevel, "failure level reached"},
           {StopReason::kMaxLevels, "max_levels"},
           {StopReason::kInterrupted, "interrupted"}}};
}

enum class Verdict { kInside, kOutside, kUndecided };
constexpr std::array<Named<Verdict>, 3> nameTable(Verdict) {
  return {{{Verdict::kInside, "inside"}, {Verdict::kOutside, "outside"}, {Verdict::kUndecided, "undecided"}}};
}
/// The estimate's interval against an analytic interval (a single value when lower == upper).
/// undecided: the estimate is not reliable or the analytic value is not finite or not in [0, 1] (not a
/// probability, as a SORM value above 1); for a single value,
/// inside when the interval contains it, else outside; for an interval, inside when the estimate's
/// interval lies within it, outside when they are disjoint, undecided when they overlap.
Verdict verdictOf(const Estimate& estimate, const Interval& analytic);
/// The same for an analytic value or interval with a stated numerical error `error` (>= 0): a value
/// v +- error is inside when the interval contains all of [v - error, v + error], outside when they are
/// disjoint, undecided otherwise; an interval is widened by `error` on each side. error = 0 is verdictOf.
Verdict verdictOf(const Estimate& estimate, const Interval& analytic, double error);

/// A score-function estimate of dPf/dsigma for one random input, from a run's own samples:
/// E[y (z_k (R^-1 z)_k - 1)] / sigma_k, with y the sample's failure indicator (crude) or its weighted
/// indicator w 1_F (importance sampling), and z the standardized inputs of the figure's arms, with
/// correlation R (the identity without coupling, where the score is z_k^2 - 1).
struct SampledSensitivity {
  int arm = 0;    ///< index into VerificationSystem::arms
  int input = 0;  ///< stacked input index (randomInputName)
  double sigma = 0.0;
  double dpf_dsigma = 0.0;  ///< per mm, or per radian
  double standard_error = 0.0;
};

/// The score of one input, d log p / d sigma_k times sigma_k, at the standardized input z: z^2 - 1
/// without coupling (c = 0); with it, z (z - shrink S) / (1 - c) - 1, where S sums z over the m arms of
/// the figure that share the input and shrink = c / (1 - c + m c), since R^-1 over them is
/// (I - shrink 11') / (1 - c).
inline double inputScore(double z, double shared_sum, double shrink, double c) {
  return c > 0.0 ? z * (z - shrink * shared_sum) / (1.0 - c) - 1.0 : z * z - 1.0;
}

/// The estimate from the sums of y s_k and (y s_k)^2 over `samples` samples: dPf/dsigma = mean / sigma,
/// with the standard error of that sample mean (0 for fewer than two samples).
SampledSensitivity sampledSensitivity(int arm, int input, double sigma, double sum, double sum2,
                                      std::uint64_t samples);

/// The normal interval dPf/dsigma +- z se at that two-sided confidence.
Interval sensitivityInterval(const SampledSensitivity& sampled, double confidence);
/// An analytic dPf/dsigma against the sampled one: inside its normal interval, outside it, or
/// undecided when the sample did not resolve it (a standard error of 0: no failure seen).
Verdict verdictOf(const SampledSensitivity& sampled, double analytic, double confidence);

/// The rho with Phi2(-beta_i, -beta_j; rho) = p_ij where beta = -Phi^-1(p) of the marginals.
/// NaN when a marginal is 0 or 1 or p_ij lies outside the attainable range [max(0, p_i + p_j - 1), min(p_i,
/// p_j)].
double impliedCorrelation(double p_i, double p_j, double p_ij);

}  // namespace mmrel::mc
