#pragma once
// One estimate of a probability, whatever estimator made it (crude Monte Carlo, importance sampling,
// subset simulation), and the one rule that checks it against an analytic value or interval.
#include <array>
#include <cstdint>
#include <limits>
#include <optional>
#include <string_view>
#include <variant>
#include <vector>

#include "mmrel/core/base/names.hpp"
#include "mmrel/core/bounds/system_bounds.hpp"
#include "mmrel/mc/engine/process_group.hpp"

namespace mmrel::mc {

/// kAuto is a choice, not an estimator: verify() resolves it (verify.hpp) and no estimate carries it.
enum class Estimator { kAuto, kCrude, kImportanceSampling, kSubsetSimulation };
constexpr std::array<Named<Estimator>, 4> nameTable(Estimator) {
  return {{{Estimator::kCrude, "crude"},
           {Estimator::kImportanceSampling, "is"},
           {Estimator::kSubsetSimulation, "subset"},
           {Estimator::kAuto, "auto"}}};
}

/// Why a sampling run stopped: crude at the sample count or the relative half-width target; importance
/// sampling at the target CoV or the sample limit; subset simulation at the failure level or the level
/// limit; kInterrupted: its caller's interrupt check, with the blocks reduced so far
/// (RunControl::report_when_interrupted).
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

/// What crude sampling adds to an estimate: the Wilson interval beside the exact one, and the sample
/// moments the batched kernel keeps (NaN where they do not apply).
struct CrudeDetail {
  Interval wilson;
  double mean_g = std::numeric_limits<double>::quiet_NaN();  ///< a component: mean of g = delta - eps
  double sd_g = mean_g;                                      ///< and its standard deviation
  /// A pair: the rho implied by Phi2 with the sampled marginals, and the sample correlation of the g.
  double rho_implied = mean_g, g_correlation = mean_g;
};

/// What importance sampling adds: the plain and the control-variate estimates, and how it ran.
struct ImportanceDetail {
  double pf_plain = 0.0, standard_error_plain = 0.0;  ///< without the control variate
  bool clipped_to_unit_interval = false;  ///< the raw headline lay outside [0, 1] and p is clipped
  bool has_control = false;
  double pf_control = 0.0, standard_error_control = 0.0;
  double control_coefficient = 0.0;  ///< b
  double variance_reduction = 1.0;   ///< Var(plain) / Var(control variate)
  /// Samples where the exact and the linearized failure disagree; the control-variate estimate is the
  /// headline only with ImportanceSettings::control_variate and at least 30 of them.
  std::uint64_t control_discordant = 0;
  bool control_used = false;
  int threads_used = 0;
  SpreadSummary spread;
};

/// One level of subset simulation (level 0: direct Monte Carlo; level i >= 1: the chains conditioned on
/// g <= the previous level's threshold).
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

/// What subset simulation adds: its levels and both of Au & Beck's c.o.v.s.
struct SubsetDetail {
  std::vector<SubsetLevel> levels;
  /// sqrt(sum_i delta_i^2): the c.o.v. of Au & Beck Sect. 5 when the correlation between the levels'
  /// estimates (through the seeds they share) is neglected, so it can understate the true c.o.v.
  double cov_au_beck = 0.0;
  /// sum_i delta_i: Au & Beck's bound delta^2 <= sum_ij delta_i delta_j, the c.o.v. if the levels'
  /// estimates were fully correlated (the estimate's cov and interval).
  double cov_upper = 0.0;
  std::uint64_t samples_per_level = 0;  ///< N
  std::uint64_t chains_per_level = 0;   ///< p0 N
  int threads_given = 0;                ///< RunControl::threads
  int threads_used = 0;                 ///< the worker count that ran (per process)
  int ranks = 1;
};

/// One estimate of a probability, whatever estimator made it. Each estimator builds its interval and
/// decides `reliable` itself; what only one estimator has is its detail.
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
  StopReason stop_reason = StopReason::kSamples;
  double seconds = 0.0;  ///< is / subset: this estimate's; crude: the run's are SamplerSummary's
  /// The score-function dPf/dsigma of every active input of the figure's arms, from the same samples
  /// (crude with CrudeSettings::sampled_sensitivities, importance sampling always).
  std::vector<SampledSensitivity> sensitivities;
  std::variant<std::monostate, CrudeDetail, ImportanceDetail, SubsetDetail> detail;

  /// Half-width of the interval relative to p (infinite when p = 0).
  double relativeHalfWidth() const;
  /// The estimator's detail, or nullptr.
  const CrudeDetail* crude() const { return std::get_if<CrudeDetail>(&detail); }
  const ImportanceDetail* importance() const { return std::get_if<ImportanceDetail>(&detail); }
  const SubsetDetail* subset() const { return std::get_if<SubsetDetail>(&detail); }
};

inline constexpr std::uint64_t kMinFailuresForVerdict = 30;

/// The crude estimate from a count. Throws InputError for samples = 0, failures > samples, or
/// confidence outside (0, 1).
Estimate crudeEstimate(std::uint64_t failures, std::uint64_t samples, double confidence);

/// Exact two-sided Clopper-Pearson interval: [B(a/2; k, n-k+1), B(1-a/2; k+1, n-k)], with 0 / 1 at k = 0 / n.
Interval clopperPearson(std::uint64_t failures, std::uint64_t samples, double confidence);
Interval wilsonInterval(std::uint64_t failures, std::uint64_t samples, double confidence);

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
/// The p-value of the check verdictOf(estimate, analytic, error) makes: of the hypothesis that the true
/// probability lies in the analytic value or interval (widened by `error`), the largest two-sided
/// p-value over it, which is the p-value at its end nearest the estimate (1 when the estimate lies in it).
/// Crude: the exact binomial test, min(1, 2 min(P_v(X <= k), P_v(X >= k))), the inversion of
/// Clopper-Pearson; is and subset: 2 Phi(-|p - v| / se), the inversion of their normal intervals. So the
/// verdict is outside exactly when the p-value is below 1 - estimate.confidence. NaN where the verdict
/// is undecided for want of a reliable estimate or of a probability to check.
double pValueOf(const Estimate& estimate, const Interval& analytic, double error = 0.0);
/// The estimate's interval at another two-sided confidence, by its estimator's own rule (crude:
/// Clopper-Pearson and the Wilson interval beside it; is: p +- z se, within [0, 1]; subset:
/// p (1 +- z cov), or [0, 1] where it is not reliable). Throws InputError for a confidence outside (0, 1).
void setConfidence(Estimate& estimate, double confidence);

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
